"""Keeping numba's cache of compiled functions consistent with the code they compiled in.

numba keys a cached function on the stamp of its own source file only. A function that calls a compiled function of
another module compiles that code into itself, so after an edit of the other module its cache would go on running
the old code: ``integrator.model_rhs`` compiles ``kernel.assemble`` (and so do ``radau5`` and ``dopri5``), and LSODA,
which calls the kernel through the fresh ``model_rhs``, would then integrate another model than radau5.
:func:`flush_if_changed` keeps the hash of the modules a module compiles in beside the cache and flushes the module's
cached functions when it differs (recompiled on first use).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from hashlib import sha256
from pathlib import Path
from types import ModuleType
from typing import Any


def cached_functions(namespace: Mapping[str, Any]) -> list[Any]:
    """The numba dispatchers with a cache among a module's globals."""
    return [f for f in namespace.values() if getattr(f, "_cache", None) is not None and hasattr(f, "py_func")]


def flush_if_changed(namespace: Mapping[str, Any], name: str, dependencies: Iterable[ModuleType]) -> None:
    """Flush the cached functions of the module whose globals are ``namespace`` when the source of any of
    ``dependencies`` changed since the cache was written; ``name`` names the stamp file (``NAME.deps.sha256``)."""
    digest = sha256(b"".join(Path(m.__file__).read_bytes() for m in dependencies)).hexdigest()
    cached = cached_functions(namespace)
    if not cached:  # numba absent: nothing is compiled
        return
    try:
        stamp = Path(cached[0]._cache.cache_path) / f"{name}.deps.sha256"
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for f in cached:
            f._cache.flush()
        stamp.write_text(digest)
    except OSError:  # a read-only cache directory: numba then caches nothing there either
        pass
