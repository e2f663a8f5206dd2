"""The one atomic write helper (scenarios.atomic) and the output folder guard (comparisons.core.outdir)."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import textwrap

import pytest

from comparisons.core.outdir import OutputFolderError, check_writable, inside, output_folder
from scenarios import atomic


def test_atomic_write_leaves_old_file_on_failure(tmp_path, monkeypatch):
    """A write that fails midway (here: in fsync, after the bytes went out) keeps the previous complete file and
    leaves no partial one."""
    target = tmp_path / "f.bin"
    atomic.atomic_write_bytes(target, b"complete")

    def broken_fsync(fd):
        raise OSError("disk on fire")

    monkeypatch.setattr(atomic.os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="disk on fire"):
        atomic.atomic_write_bytes(target, b"half-written")
    assert target.read_bytes() == b"complete"
    assert [p.name for p in tmp_path.iterdir()] == ["f.bin"]


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o002, 0o664)])
def test_files_get_the_users_umask(tmp_path, umask, mode):
    """Files are created as open() would create them (0666 less the umask), not mkstemp's 0600: a shared report
    folder and committed baselines stay readable to the team."""
    old = os.umask(umask)
    try:
        atomic.atomic_write_bytes(tmp_path / "a.json", b"{}")
        with atomic.atomic_path(tmp_path / "b.rrd") as tmp:
            tmp.write_bytes(b"rrd")
    finally:
        os.umask(old)
    for name in ("a.json", "b.rrd"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == mode, name


def test_stale_temporaries_are_removed_and_nothing_else(tmp_path):
    """remove_stale_temporaries deletes the .NAME.XXXXXXXX.tmp files of killed writes (any depth) and keeps
    ordinary files, dot files and the lock."""
    stale = [tmp_path / ".report.html.k2j3h4l5.tmp", tmp_path / "scenarios" / "x" / ".a.parquet.abcdefgh.tmp"]
    keep = [tmp_path / "report.html", tmp_path / ".xval.lock", tmp_path / "notes.tmp", tmp_path / ".hidden"]
    for p in stale + keep:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"x")
    removed = atomic.remove_stale_temporaries(tmp_path)
    assert sorted(removed) == sorted(stale)
    assert all(p.exists() for p in keep) and not any(p.exists() for p in stale)


def test_sigterm_during_a_write_leaves_a_temporary_that_the_next_run_removes(tmp_path):
    """A process killed (SIGKILL: no handler runs) while an atomic write is open leaves only its temporary file
    and never a half-written target; the next run that takes the folder removes it."""
    code = textwrap.dedent(
        f"""
        import os, signal, sys
        from scenarios.atomic import atomic_path
        with atomic_path(r"{tmp_path}/report.html") as tmp:
            tmp.write_bytes(b"half")
            os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True)
    assert proc.returncode == -9
    names = [p.name for p in tmp_path.iterdir()]
    assert "report.html" not in names and len(names) == 1 and atomic.is_temporary(tmp_path / names[0])
    logs = []
    with output_folder(tmp_path, log=logs.append):
        pass
    assert [p.name for p in tmp_path.iterdir()] == [".xval.lock"]
    assert logs and "removed 1 temporary" in logs[0]


def test_a_second_run_into_the_same_folder_is_refused(tmp_path):
    """While one process holds OUT (its flock), another refuses at once, naming the holder; after it ends the
    folder is free again (the kernel drops the lock with the process, so no stale lock survives a kill)."""
    code = textwrap.dedent(
        f"""
        import sys, time
        from comparisons.core.outdir import output_folder
        with output_folder(r"{tmp_path}"):
            print("held", flush=True)
            sys.stdin.readline()
        """
    )
    holder = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(OutputFolderError, match=f"another xval run.*pid {holder.pid}"):
            with output_folder(tmp_path):
                pass
    finally:
        holder.communicate("\n", timeout=30)
    with output_folder(tmp_path):
        pass


def test_output_folder_must_be_a_writable_folder(tmp_path):
    """--out that is a file, or a folder without write permission, is refused before anything runs."""
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(OutputFolderError, match="not a folder"):
        check_writable(f)
    with pytest.raises(OutputFolderError, match="not a writable folder"):
        check_writable(f / "sub")
    if os.geteuid() != 0:  # root writes anywhere: the permission case is only testable as a normal user
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o555)
        with pytest.raises(OutputFolderError, match="not a writable folder"):
            check_writable(ro)


@pytest.mark.parametrize("name", ["../../../x", "/etc/passwd", "a/../../b", "..", "scenarios/../../up"])
def test_no_name_can_write_outside_the_output_folder(tmp_path, name):
    """inside() refuses a path part that is not a plain file name, and a path that a symlink leads outside --out
    (defence in depth behind the scenario name pattern, which refuses such names when the scenario loads)."""
    with pytest.raises(OutputFolderError, match="outside the output folder"):
        inside(tmp_path, "scenarios", name, "result.json")
    (tmp_path / "scenarios").mkdir(exist_ok=True)
    (tmp_path / "scenarios" / "link").symlink_to("/tmp")
    with pytest.raises(OutputFolderError, match="outside the output folder"):
        inside(tmp_path, "scenarios", "link", "result.json")
    assert inside(tmp_path, "scenarios", "gg_ok-1.2", "result.json").is_relative_to(tmp_path.resolve())
