"""Recordings and reports as a person sees them: headless Chromium, driven over the DevTools protocol.

Chromium is Debian's ``chromium`` package (``.ci/install_browser.sh``). The DevTools protocol runs over
``--remote-debugging-pipe`` (NUL-terminated JSON on file descriptors 3 and 4), so no port has to be
picked for the browser and no websocket package is needed: Python's standard library is enough.

Screenshots go to ``$XVAL_ARTIFACTS`` when set (CI keeps them), else to the test's ``tmp_path``.
Outside CI the tests skip when Chromium is missing; in CI (``CI`` set) a missing Chromium fails.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse
import urllib.request
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytestmark = pytest.mark.browser

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--mute-audio",
]
WINDOW = (1600, 1000)
#: the viewer (wasm, software WebGL) needs ~40 s on this machine to show a recording; bound the wait
VIEWER_TIMEOUT_S = 150.0


# --------------------------------------------------------------------------- Chromium over the DevTools pipe
def chromium_executable() -> str | None:
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


class CdpError(RuntimeError):
    """A DevTools command failed or timed out."""


class Chromium:
    """A headless Chromium process driven over ``--remote-debugging-pipe``; use as a context manager."""

    def __init__(self, executable: str, *, window: tuple[int, int] = WINDOW) -> None:
        self.executable = executable
        self.window = window
        self._next_id = 0
        self._responses: dict[int, dict[str, Any]] = {}
        self._events: list[dict[str, Any]] = []
        self._cond = threading.Condition()
        self._closed = False
        self.proc: subprocess.Popen[bytes] | None = None
        self.profile: str | None = None

    def __enter__(self) -> Chromium:
        self.profile = tempfile.mkdtemp(prefix="xval-chromium-")
        cmd_r, cmd_w = os.pipe()  # we write commands, Chromium reads them on fd 3
        res_r, res_w = os.pipe()  # Chromium writes responses on fd 4

        def child_fds() -> None:  # runs in the child before exec: put the pipe ends on fds 3 and 4
            a, b = os.dup(cmd_r), os.dup(res_w)  # dup first, so dup2 cannot clobber an end sitting on 3 or 4
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [
            self.executable,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={self.profile}",
            f"--window-size={self.window[0]},{self.window[1]}",
            "--remote-debugging-pipe",
            "about:blank",
        ]
        try:
            self.proc = subprocess.Popen(
                args,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                preexec_fn=child_fds,
                pass_fds=(3, 4),
                start_new_session=True,  # its zygote and renderers form one process group, ended together
            )
        finally:
            os.close(cmd_r)
            os.close(res_w)
        self._write_fd = cmd_w
        self._read_fd = res_r
        self._reader = threading.Thread(target=self._read_loop, daemon=True)
        self._reader.start()
        self.call("Browser.getVersion", timeout=30.0)
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self.proc is not None:
            with contextlib.suppress(Exception):
                self.call("Browser.close", timeout=5.0)
            stop_process_group(self.proc)
            self.proc = None
        for fd in (getattr(self, "_write_fd", None), getattr(self, "_read_fd", None)):
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._write_fd = self._read_fd = None  # type: ignore[assignment]
        if self.profile:
            shutil.rmtree(self.profile, ignore_errors=True)
            self.profile = None

    def _read_loop(self) -> None:
        buf = b""
        while True:
            try:
                data = os.read(self._read_fd, 1 << 20)
            except OSError:
                data = b""
            if not data:
                with self._cond:
                    self._closed = True
                    self._cond.notify_all()
                return
            buf += data
            *messages, buf = buf.split(b"\0")
            with self._cond:
                for raw in messages:
                    msg = json.loads(raw)
                    if "id" in msg:
                        self._responses[msg["id"]] = msg
                    else:
                        self._events.append(msg)
                self._cond.notify_all()

    def call(self, method: str, params: dict[str, Any] | None = None, *, session: str | None = None,
             timeout: float = 60.0) -> dict[str, Any]:  # fmt: skip
        """Send one DevTools command and wait for its result."""
        with self._cond:
            self._next_id += 1
            msg_id = self._next_id
        msg: dict[str, Any] = {"id": msg_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._write_fd, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._cond:
            while msg_id not in self._responses:
                left = deadline - time.monotonic()
                if self._closed or left <= 0:
                    raise CdpError(f"{method}: no answer ({'browser gone' if self._closed else 'timeout'})")
                self._cond.wait(left)
            reply = self._responses.pop(msg_id)
        if "error" in reply:
            raise CdpError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def events(self, method: str) -> list[dict[str, Any]]:
        with self._cond:
            return [e for e in self._events if e.get("method") == method]

    def new_page(self) -> Page:
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        page = Page(self, session)
        page.call("Page.enable")
        page.call("Runtime.enable")
        page.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": self.window[0], "height": self.window[1], "deviceScaleFactor": 1, "mobile": False},
        )
        return page


class Page:
    """One tab: navigate, evaluate JavaScript, take screenshots."""

    def __init__(self, browser: Chromium, session: str) -> None:
        self.browser = browser
        self.session = session

    def call(self, method: str, params: dict[str, Any] | None = None, timeout: float = 60.0) -> dict[str, Any]:
        return self.browser.call(method, params, session=self.session, timeout=timeout)

    def navigate(self, url: str) -> None:
        result = self.call("Page.navigate", {"url": url})
        if result.get("errorText"):
            raise CdpError(f"navigate {url}: {result['errorText']}")

    def evaluate(self, expression: str, timeout: float = 30.0) -> Any:
        result = self.call(
            "Runtime.evaluate", {"expression": expression, "returnByValue": True, "awaitPromise": True}, timeout
        )
        if "exceptionDetails" in result:
            raise CdpError(f"evaluate {expression!r}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float, poll_s: float = 1.0) -> Any:
        """Poll a JavaScript expression until it is truthy; its last value, or CdpError after ``timeout``."""
        deadline = time.monotonic() + timeout
        value: Any = None
        while time.monotonic() < deadline:
            with contextlib.suppress(CdpError):
                value = self.evaluate(expression)
                if value:
                    return value
            time.sleep(poll_s)
        raise CdpError(f"{expression!r} still {value!r} after {timeout} s")

    def screenshot(self, path: Path) -> Path:
        data = self.call("Page.captureScreenshot", {"format": "png"}, timeout=60.0)["data"]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(base64.b64decode(data))
        return path


def stop_process_group(proc: subprocess.Popen[Any], timeout: float = 10.0) -> None:
    """End a process started with ``start_new_session=True`` and everything it spawned (its own group only)."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, 15)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, 9)
            proc.wait(timeout)
    else:  # the leader is gone; its children may not be
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, 9)


# --------------------------------------------------------------------------- PNG checks
def png_pixels(path: Path) -> np.ndarray:
    """RGB pixels (h, w, 3) of a PNG; Pillow comes with rerun-sdk."""
    from PIL import Image

    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"))


def assert_not_blank(png: Path, min_std: float = 5.0, min_colors: int = 20) -> None:
    """A screenshot shows something: pixel values vary and more than a few colours appear."""
    px = png_pixels(png)
    std = float(px.std())
    colors = len(np.unique(px[::4, ::4].reshape(-1, 3), axis=0))
    assert std > min_std and colors > min_colors, f"{png} looks blank: std {std:.2f}, {colors} colours"


# --------------------------------------------------------------------------- fixtures and helpers
def artifacts_dir(tmp_path: Path) -> Path:
    root = os.environ.get("XVAL_ARTIFACTS")
    out = Path(root) if root else tmp_path
    out.mkdir(parents=True, exist_ok=True)
    return out


@pytest.fixture(scope="module")
def chromium() -> Iterator[Chromium]:
    exe = chromium_executable()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("Chromium is not installed, and CI must run the browser tests (run .ci/install_browser.sh)")
        pytest.skip("Chromium is not installed (apt-get install chromium, or .ci/install_browser.sh)")
    with Chromium(exe) as browser:
        yield browser


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rerun_executable() -> str:
    exe = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    if not Path(exe).exists():
        pytest.skip("the rerun CLI (rerun-sdk) is not installed") if not os.environ.get("CI") else pytest.fail(
            "the rerun CLI (rerun-sdk) is not installed"
        )
    return exe


@contextlib.contextmanager
def serve_recording(rrd: Path, log: Path) -> Iterator[str]:
    """Serve ``rrd`` with rerun's web viewer on 127.0.0.1; yields the viewer URL that loads it."""
    web_port, grpc_port = free_port(), free_port()
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [
                rerun_executable(),
                "--serve-web",
                "--bind",
                "127.0.0.1",
                "--web-viewer-port",
                str(web_port),
                "--port",
                str(grpc_port),
                str(rrd),
            ],  # fmt: skip
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    try:
        deadline = time.monotonic() + 60.0
        while True:  # the HTTP server answers once the viewer is hosted
            if proc.poll() is not None:
                raise RuntimeError(f"rerun exited with {proc.returncode}: {log.read_text(errors='replace')[-2000:]}")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{web_port}/", timeout=2) as reply:
                    if reply.status == 200:
                        break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.3)
        source = urllib.parse.quote(f"rerun+http://127.0.0.1:{grpc_port}/proxy", safe="")
        yield f"http://127.0.0.1:{web_port}/?url={source}"
    finally:
        stop_process_group(proc)


def open_and_check_html(
    path: str | os.PathLike[str],
    browser: Chromium | None = None,
    out_dir: str | os.PathLike[str] | None = None,
    *,
    timeout: float = 60.0,
) -> Path:
    """Open a self-contained HTML file, check that every ``<img>`` loaded, screenshot it; returns the PNG path.

    Reusable for the real report (``open_and_check_html("out/report.html")``): without ``browser`` it starts
    (and ends) its own headless Chromium; the screenshot goes to ``out_dir``, else ``$XVAL_ARTIFACTS``, else
    beside the HTML file. Fails naming the images that did not load; ``complete && naturalWidth > 0`` is
    how a browser says an image was fetched and decoded.
    """
    path = Path(path).resolve()
    if out_dir is None:
        out_dir = os.environ.get("XVAL_ARTIFACTS") or path.parent
    out = Path(out_dir)
    if browser is None:
        exe = chromium_executable()
        if exe is None:
            raise RuntimeError("Chromium is not installed (.ci/install_browser.sh)")
        with Chromium(exe) as own:
            return open_and_check_html(path, own, out, timeout=timeout)
    page = browser.new_page()
    try:
        page.navigate(path.as_uri())
        page.wait_for("document.readyState === 'complete'", timeout)
        check = (
            "(() => { const imgs = Array.from(document.images);"
            " return {n: imgs.length, bad: imgs.filter(i => !(i.complete && i.naturalWidth > 0))"
            ".map(i => (i.getAttribute('src') || '').slice(0, 80))}; })()"
        )
        deadline = time.monotonic() + timeout
        state = page.evaluate(check)
        while state["bad"] and time.monotonic() < deadline:  # large images may still be decoding
            time.sleep(0.5)
            state = page.evaluate(check)
        assert not state["bad"], f"{path.name}: {len(state['bad'])} of {state['n']} images did not load: {state['bad']}"
        return page.screenshot(out / f"{path.stem}.png")
    finally:
        with contextlib.suppress(CdpError):
            page.call("Page.close")


# --------------------------------------------------------------------------- tests
@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real recording: reference model (gg_pitch_impulse_deploying_flexible, 2000 s) and a perturbed copy."""
    pytest.importorskip("rerun")
    from test_recording import make_recording  # tests/ is on sys.path under pytest

    return make_recording(tmp_path_factory.mktemp("rrd") / "gg_pitch_impulse_deploying_flexible.rrd")


# the viewer page keeps its wasm app in window._handle (rerun's index.html); save_recording() and
# save_blueprint() encode what the viewer has loaded as RRD bytes, which we read back with rerun's reader
_JS_VIEWER_BYTES = """(() => {
  const h = window._handle;
  if (!h) return {state: 'starting'};
  if (h.has_panicked()) return {state: 'panicked', message: String(h.panic_message())};
  const out = {state: 'running'};
  for (const what of ['recording', 'blueprint']) {
    try {
      const bytes = what === 'recording' ? h.save_recording() : h.save_blueprint();
      let s = '';
      for (let i = 0; i < bytes.length; i += 0x8000) {
        s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
      }
      out[what] = btoa(s);
    } catch (e) { out[what] = null; out[what + '_error'] = String(e); }
  }
  return out;
})()"""


def viewer_contents(page: Page, scratch: Path, timeout: float) -> tuple[dict[str, int], set[str]]:
    """Wait until the viewer holds the whole recording; returns (rows per entity path, blueprint view names).

    "Whole": the recording the viewer re-encodes has the same rows per entity twice in a row (the data
    streams in from rerun's gRPC server, so a partial recording is seen first).
    """
    deadline = time.monotonic() + timeout
    previous: dict[str, int] | None = None
    state: dict[str, Any] = {}
    while time.monotonic() < deadline:
        state = page.evaluate(_JS_VIEWER_BYTES, timeout=60.0) or {}
        if state.get("state") == "panicked":
            raise AssertionError(f"the viewer crashed: {state.get('message')}")
        if state.get("recording"):
            rows = rrd_rows(base64.b64decode(state["recording"]), scratch / "viewer-recording.rrd")
            if rows and rows == previous and state.get("blueprint"):
                blueprint = base64.b64decode(state["blueprint"])
                return rows, blueprint_view_names(blueprint, scratch / "viewer-blueprint.rbl")
            previous = rows
        time.sleep(2.0)
    raise AssertionError(f"the viewer did not load the recording within {timeout} s: {str(state)[:300]}")


def rrd_rows(data: bytes | Path, scratch: Path) -> dict[str, int]:
    """Rows per entity path (static and temporal) of an RRD, by rerun's reader; {} if it cannot be read yet."""
    from rerun.chunk import RrdReader

    if isinstance(data, bytes):
        scratch.write_bytes(data)
        data = scratch
    rows: dict[str, int] = {}
    try:
        reader = RrdReader(str(data))
        if not reader.recordings():
            return {}
        for chunk in reader.stream().to_chunks():
            rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    except Exception:  # a recording still streaming in may not encode/decode whole yet
        return {}
    return rows


def blueprint_view_names(data: bytes, scratch: Path) -> set[str]:
    from rerun.chunk import RrdReader

    scratch.write_bytes(data)
    reader = RrdReader(str(scratch))
    names: set[str] = set()
    for store in reader.blueprints() or reader.recordings():
        for chunk in reader.stream(store=store).to_chunks():
            batch = chunk.to_record_batch()
            if "ViewBlueprint:display_name" in batch.schema.names:
                names.update(x[0] for x in batch.column("ViewBlueprint:display_name").to_pylist() if x)
    return names


def wait_for_steady_picture(page: Page, folder: Path, timeout: float) -> Path:
    """Screenshots every 3 s until two in a row agree (mean |difference| < 1 grey level): the final picture."""
    deadline = time.monotonic() + timeout
    previous: np.ndarray | None = None
    shot = folder / "frame00.png"
    for k in range(1000):
        shot = page.screenshot(folder / f"frame{k:02d}.png")
        px = png_pixels(shot).astype(np.int16)
        if previous is not None and float(np.mean(np.abs(px - previous))) < 1.0:
            return shot
        if time.monotonic() > deadline:
            break
        previous = px
        time.sleep(3.0)
    return shot


def test_viewer_shows_recording(chromium: Chromium, recording: Path, tmp_path: Path) -> None:
    """Rerun's web viewer, served on 127.0.0.1, loads the whole recording with its blueprint in headless Chromium.

    Checks: the page is the Rerun viewer and its wasm app starts without a panic; the recording the viewer
    holds (re-encoded by the viewer itself, read back with rerun's reader) has exactly the entity paths and
    row counts of the file; the viewer's active blueprint has our views (3D, attitude, tip deflections,
    errors); the final screenshot (kept as an artefact) is not blank. The panels are drawn into one WebGL
    canvas, so the screenshot is the only evidence of what a person sees (looked at: docs/recording.md).
    Timeout: the viewer needed 16-42 s here to hold the data (wasm on a software rasterizer); bounded at 150 s.
    """
    out = artifacts_dir(tmp_path)
    expected = rrd_rows(recording, tmp_path / "unused.rrd")
    assert expected, "the test recording cannot be read"
    t0 = time.monotonic()
    with serve_recording(recording, out / "rerun-serve.log") as url:
        page = chromium.new_page()
        page.navigate(url)
        page.wait_for("document.readyState === 'complete'", 60.0)
        assert "Rerun" in page.evaluate("document.title")
        assert page.evaluate("document.querySelector('canvas') !== null")
        rows, views = viewer_contents(page, tmp_path, VIEWER_TIMEOUT_S)
        loaded_s = time.monotonic() - t0
        shot = wait_for_steady_picture(page, out / "viewer-frames", max(20.0, VIEWER_TIMEOUT_S - loaded_s))
        final = out / "viewer.png"
        shutil.copyfile(shot, final)
        page.call("Page.close")
    user = {e: n for e, n in expected.items() if not e.startswith("/__")}
    assert {e: rows.get(e) for e in user} == user
    for name in (
        "Spacecraft in the orbital frame (system CM)",
        "Attitude: roll, yaw, pitch [rad]",
        "Tip deflections [m]",
        "Error: Attitude: roll, yaw, pitch [rad]",
    ):
        assert name in views, f"view {name!r} not in the viewer's blueprint {sorted(views)}"
    assert_not_blank(final, min_colors=200)
    print(f"viewer held the recording after {loaded_s:.1f} s, screenshot {final} after {time.monotonic() - t0:.1f} s")


def test_html_images_load(chromium: Chromium, tmp_path: Path) -> None:
    """open_and_check_html passes a self-contained page whose embedded PNG loads, and fails on a broken one.

    The broken image (invalid base64 payload) proves the check can fail; the good page's screenshot must
    not be blank (it has a heading, text and a coloured image).
    """
    out = artifacts_dir(tmp_path)
    png = _gradient_png(64, 48)
    good = tmp_path / "report_sample.html"
    good.write_text(
        "<!doctype html><html><head><meta charset='utf-8'><title>sample report</title></head>"
        "<body style='font-family: sans-serif'><h1>Sample report</h1><p>An embedded figure:</p>"
        f"<img alt='gradient' width='320' height='240' src='data:image/png;base64,{base64.b64encode(png).decode()}'>"
        "</body></html>"
    )
    shot = open_and_check_html(good, chromium, out)
    assert shot.exists()
    assert_not_blank(shot, min_colors=20)

    bad = tmp_path / "report_broken.html"
    bad.write_text("<!doctype html><html><body><img src='data:image/png;base64,AAAA'></body></html>")
    with pytest.raises(AssertionError, match="1 of 1 images did not load"):
        open_and_check_html(bad, chromium, out, timeout=3.0)


def _gradient_png(width: int, height: int) -> bytes:
    """A small RGB PNG (colour gradient), written with the standard library."""
    y, x = np.mgrid[0:height, 0:width]
    rgb = np.stack([x * 255 // (width - 1), y * 255 // (height - 1), 255 - x * 255 // (width - 1)], -1)
    rows = b"".join(b"\0" + rgb[r].astype(np.uint8).tobytes() for r in range(height))

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


def test_real_report_opens_with_its_plots(chromium: Chromium, tmp_path: Path) -> None:
    """The report.html that `xval compare` writes opens offline in Chromium with every embedded plot decoded,
    and shows the summary table with the scenario's verdict (as a reviewer would see it)."""
    from comparisons.cli import main

    for name, modes in (("a", 2), ("b", 1)):
        args = ["run", "gg_pitch_impulse_fixed_flexible", "--out", str(tmp_path / name), "--quiet",
                "--set", "output.duration_orbits=0.2", "--set", f"reference.modes_per_direction={modes}"]  # fmt: skip
        assert main(args) == 0
    out = tmp_path / "report"
    main(["compare", str(tmp_path / "a" / "trajectory.parquet"), str(tmp_path / "b" / "trajectory.parquet"),
          "--out", str(out), "--no-recording"])  # fmt: skip
    shot = open_and_check_html(out / "report.html", chromium, artifacts_dir(tmp_path))
    assert_not_blank(shot)
    page = chromium.new_page()
    try:
        page.navigate((out / "report.html").resolve().as_uri())
        page.wait_for("document.readyState === 'complete'", 30.0)
        n_images = page.evaluate("document.images.length")
        summary = page.evaluate("document.querySelector('table').innerText")
    finally:
        with contextlib.suppress(CdpError):
            page.call("Page.close")
    assert n_images == 2, "overlay and error plots"
    assert "gg_pitch_impulse_fixed_flexible" in summary and ("PASS" in summary or "FAIL" in summary)
