"""How the package's code is compiled and cached: the ``njit`` decorator and the guard that keeps numba's cache
consistent with the code a cached function compiled in.

numba keys a cached function on the stamp of its own source file only. A function that calls a compiled function of
another module compiles that code into itself, so after an edit of the other module its cache would go on running
the old code: ``kernel.model_rhs`` compiles ``linalg.spd_solve`` in, and both integrators compile the kernel, so
LSODA, which calls the fresh ``model_rhs``, would integrate another model than a stale ``radau5``.
:func:`flush_if_changed` keeps the hash of the modules a module compiles in beside its cache and flushes the module's
cached functions when it differs (recompiled on first use).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import partial
from hashlib import sha256
from pathlib import Path
from types import ModuleType
from typing import Any

from numba import njit as _numba_njit

#: numba's njit with numpy's error model, for every compiled function of the package: a division by zero gives inf
#: or nan (which the integrators test for) instead of raising, and the compiled loops carry no zero-divisor checks
#: (3 % of a right-hand-side call; LSODA's, dopri5's and radau5's trajectories bit-identical to numba's default)
njit = partial(_numba_njit, error_model="numpy")


def cached_functions(namespace: Mapping[str, Any]) -> list[Any]:
    """The numba dispatchers with a cache among a module's globals."""
    return [f for f in namespace.values() if getattr(f, "_cache", None) is not None and hasattr(f, "py_func")]


def flush_if_changed(namespace: Mapping[str, Any], name: str, dependencies: Iterable[ModuleType]) -> None:
    """Flush the cached functions of the module whose globals are ``namespace`` when the source of any of
    ``dependencies`` (every module it compiles in, directly or through another) changed since the cache was written;
    ``name`` names the stamp file (``NAME.deps.sha256``) in the module's cache directory."""
    digest = sha256(b"".join(Path(m.__file__).read_bytes() for m in dependencies)).hexdigest()
    cached = cached_functions(namespace)
    if not cached:
        raise ValueError(f"{name}: no cached compiled function to guard")
    try:
        stamp = Path(cached[0]._cache.cache_path) / f"{name}.deps.sha256"
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for f in cached:
            f._cache.flush()
        stamp.write_text(digest)
    except OSError:  # a read-only cache directory: numba then caches nothing there either
        pass
