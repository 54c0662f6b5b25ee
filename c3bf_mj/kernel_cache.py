"""Numba's on-disk cache for kernels that compile functions of other modules.

Numba checks a cached function against its own file only. A kernel that compiles the plain-float
functions of other modules (the models of ``dynamics/``, the barriers' per-obstacle terms) into
itself would keep running their old code after they change. ``drop_stale_cache`` keeps a digest
of those sources beside the cache (in the package's ``__pycache__``) and drops the kernel's cache
files when it changes.
"""

from __future__ import annotations

import hashlib
import inspect
from pathlib import Path


def drop_stale_cache(kernel: str, modules, also: str = "") -> None:
    """Drop ``kernel``'s (a module name of this package, e.g. "row_kernel") cached compiled
    functions when the sources of ``modules`` (the kernel's own module among them) changed, or
    ``also`` (anything else the compiled code depends on, e.g. a C library's version)."""
    sources = "".join(inspect.getsource(m) for m in modules) + also
    digest = hashlib.sha256(sources.encode()).hexdigest()
    cache = Path(__file__).parent / "__pycache__"
    stamp = cache / f"{kernel}.sources"
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    try:
        for p in cache.glob(f"{kernel}.*.nb[ic]"):
            p.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # a read-only install: its sources do not change either
        pass


def compiled_with(fn, **helpers):
    """``njit(cache=True)`` of the plain function ``fn`` whose module-level helpers (by name) are the
    compiled ``helpers``: Numba resolves a callee through the function's globals, and a plain
    function there cannot be typed; ``fn`` itself and its module stay free of Numba."""
    import types

    from numba import njit

    scope = dict(fn.__globals__, **helpers)
    return njit(cache=True)(types.FunctionType(fn.__code__, scope, fn.__name__, fn.__defaults__, fn.__closure__))
