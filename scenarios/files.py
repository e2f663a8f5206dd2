"""Reading a user's file, bounded (``docs/comparisons.md``, "Bounds on inputs"): a regular file of bounded size,
TOML text whose nesting is bounded before the parser recurses into it. The one implementation for the scenario
files, suite files and sweeps read here and the column maps and trajectories the comparisons read; each caller
names what the file is and the error class it raises."""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path
from typing import Any

#: the deepest nesting of arrays and inline tables read from a TOML file (the parser recurses once per level)
MAX_TOML_DEPTH = 32


def file_kind(mode: int) -> str:
    """What a non-regular file is, in words."""
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):  # fmt: skip
        if test(mode):
            return name
    return "not a regular file"


def regular_file(
    path: Path, what: str, max_bytes: int | None = None, *, error: type[Exception] = ValueError
) -> os.stat_result:
    """``path`` is a regular file of at most ``max_bytes`` (its stat); else ``error`` saying what it is instead:
    missing, a folder, a FIFO (reading it would block), a socket or device, or too large."""
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except (OSError, ValueError) as exc:  # ValueError: an embedded NUL byte
        raise error(f"{path}: cannot read the {what} ({getattr(exc, 'strerror', None) or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = file_kind(st.st_mode)
        raise error(f"{path}: is {kind}, not a {what}" if kind.startswith("a") else f"{path}: {kind}")
    if max_bytes is not None and st.st_size > max_bytes:
        raise error(f"{path}: {st.st_size} bytes, more than the {max_bytes} a {what} may have")
    return st


def toml_depth(text: str) -> tuple[int, int]:
    """The deepest nesting of arrays and inline tables in TOML ``text`` and the line where it is reached (strings
    and comments skipped), without parsing it: the parser recurses once per level."""
    depth = deepest = 0
    line = where = 1
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
        elif c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        elif c in "\"'":
            quote_ = c * 3 if text.startswith(c * 3, i) else c
            j = i + len(quote_)
            while j < n and not text.startswith(quote_, j):
                if c == '"' and text[j] == "\\":
                    j += 1
                elif text[j] == "\n":
                    if len(quote_) == 1:
                        break  # an unterminated string: the parser reports it
                    line += 1
                j += 1
            i = j + len(quote_)
            continue
        elif c in "[{":
            depth += 1
            if depth > deepest:
                deepest, where = depth, line
        elif c in "]}":
            depth = max(0, depth - 1)
        i += 1
    return deepest, where


def read_toml_file(
    path: Path, what: str, max_bytes: int, *, error: type[Exception] = ValueError, suffix: str | None = ".toml"
) -> dict[str, Any]:
    """The table of the TOML file ``path``: a regular file (:func:`regular_file`) ending in ``suffix``, at most
    ``max_bytes``, UTF-8, nested at most MAX_TOML_DEPTH deep; every failure an ``error`` naming the file."""
    path = Path(path)
    regular_file(path, what, max_bytes, error=error)
    if suffix is not None and path.suffix != suffix:
        raise error(f"{path}: a {what} must end in {suffix}")
    try:
        with path.open("rb") as fh:
            blob = fh.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"{path}: cannot read the {what} ({exc.strerror or exc})") from None
    try:
        text = blob.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte {exc.start}); TOML files are UTF-8") from None
    depth, line = toml_depth(text)
    if depth > MAX_TOML_DEPTH:
        raise error(f"{path}: line {line}: arrays or tables nested {depth} deep, more than {MAX_TOML_DEPTH}")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: invalid TOML: {exc}") from None
    except (ValueError, RecursionError) as exc:  # a 5000-digit integer; nesting the depth scan missed
        raise error(f"{path}: invalid TOML ({type(exc).__name__}: {str(exc)[:200]})") from None
