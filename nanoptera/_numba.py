"""Whether numba kernels will compile on their first call: :func:`compiled_or_cached`."""
from __future__ import annotations

__all__ = ["compiled_or_cached"]


def compiled_or_cached(kernels) -> bool:
    """Whether every numba dispatcher of ``kernels`` is compiled in this process or held by
    numba's on-disk cache for the current source (its first call then compiles nothing)."""
    for kernel in kernels:
        if kernel.signatures:
            continue
        try:
            if not kernel._cache._cache_file._load_index():   # numba's cache index of the kernel
                return False
        except Exception:   # another numba: no way to tell, assume it is compiled
            continue
    return True
