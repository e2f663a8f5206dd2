"""Strict JSON for every file the comparisons write: no NaN or Infinity tokens (which are not JSON), numpy
scalars as numbers, and a named error for a file that is not the JSON it should be."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from comparisons.core.errors import InputError


class JsonFileError(InputError):
    """A JSON input file is missing, unreadable or malformed; the message names the file."""


def json_ready(x: Any) -> Any:
    """A copy of ``x`` that ``json.dumps(..., allow_nan=False)`` accepts: non-finite floats become None."""
    if isinstance(x, dict):
        return {str(k): json_ready(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_ready(v) for v in x]
    if hasattr(x, "item") and not isinstance(x, (str, bytes)):  # numpy scalar
        x = x.item()
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if x is None or isinstance(x, (bool, int, str)):
        return x
    return str(x)


def dumps(x: Any, **kw: Any) -> str:
    return json.dumps(json_ready(x), allow_nan=False, **kw)


def read_json(path: Path, what: str = "JSON file") -> Any:
    """Parse ``path``; any failure (missing, unreadable, not UTF-8, malformed) is a JsonFileError naming it."""
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise JsonFileError(f"{path}: {what} not found") from exc
    except IsADirectoryError as exc:
        raise JsonFileError(f"{path}: is a directory, not a {what}") from exc
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise JsonFileError(f"{path}: not a readable {what} ({type(exc).__name__}: {exc})") from exc
