"""The one bounded reader of user files (``scenarios/files.py``): each refusal names the file and says what it is
instead, with the caller's error class; the nesting scan agrees with the parser's structure."""

from __future__ import annotations

import os

import pytest

from scenarios.files import MAX_TOML_DEPTH, read_toml_file, regular_file, toml_depth


class Refused(ValueError):
    pass


def test_regular_file_names_what_the_path_is_instead(tmp_path):
    """Missing, a folder, a FIFO (reading it would block) and an oversized file are refused with the caller's error,
    naming the path and the caller's word for the file; a regular file within the bound passes."""
    ok = tmp_path / "ok.toml"
    ok.write_text("a = 1\n")
    assert regular_file(ok, "map", 6, error=Refused).st_size == 6
    with pytest.raises(Refused, match=r"absent\.toml: no such map$"):
        regular_file(tmp_path / "absent.toml", "map", error=Refused)
    with pytest.raises(Refused, match=r": is a folder, not a map$"):
        regular_file(tmp_path, "map", error=Refused)
    with pytest.raises(Refused, match=r"ok\.toml: 6 bytes, more than the 5 a map may have"):
        regular_file(ok, "map", 5, error=Refused)
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "pipe")
        with pytest.raises(Refused, match=r"pipe: is a FIFO \(named pipe\), not a map"):
            regular_file(tmp_path / "pipe", "map", error=Refused)


@pytest.mark.parametrize(
    ("text", "depth", "line"),
    [
        ("a = 1\n", 0, 1),
        ("a = [1, [2, [3]]]\n", 3, 1),
        ("x = 1\nt = { a = { b = [1] } }\n", 3, 2),
        ('s = "[[[[[["  # [[[[\n', 0, 1),  # brackets in strings and comments do not count
        ("s = '''\n[[[\n'''\nb = [1]\n", 1, 4),
    ],
)
def test_toml_depth_skips_strings_and_comments(text, depth, line):
    """Hand-counted nesting of arrays and inline tables, and the line it is first reached on."""
    assert toml_depth(text) == (depth, line)


def test_read_toml_file_refuses_each_kind_of_bad_file(tmp_path):
    """Another suffix, bytes that are not UTF-8, nesting beyond MAX_TOML_DEPTH (before the parser recurses), invalid
    TOML: each a named refusal; a good file parses."""
    good = tmp_path / "good.toml"
    good.write_text('name = "x"\n[t]\nv = [1, 2]\n')
    assert read_toml_file(good, "scenario file", 1000, error=Refused) == {"name": "x", "t": {"v": [1, 2]}}
    other = tmp_path / "good.txt"
    other.write_text("a = 1\n")
    with pytest.raises(Refused, match=r"good\.txt: a scenario file must end in \.toml"):
        read_toml_file(other, "scenario file", 1000, error=Refused)
    assert read_toml_file(other, "map", 1000, error=Refused, suffix=None) == {"a": 1}
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b'a = "caf\xe9"\n')
    with pytest.raises(Refused, match=r"latin\.toml: not UTF-8 text \(byte 8\)"):
        read_toml_file(latin, "scenario file", 1000, error=Refused)
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * (MAX_TOML_DEPTH + 1) + "]" * (MAX_TOML_DEPTH + 1) + "\n")
    with pytest.raises(Refused, match=rf"line 1: arrays or tables nested {MAX_TOML_DEPTH + 1} deep"):
        read_toml_file(deep, "scenario file", 1000, error=Refused)
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(Refused, match=r"bad\.toml: invalid TOML"):
        read_toml_file(bad, "scenario file", 1000, error=Refused)
