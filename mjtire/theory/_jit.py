"""The one numba policy of mjtire.theory: nopython, cached, numpy error model; the cache
follows every compiled source file of the package (`mjtire._jit.stamp_with_package_sources`)."""
from numba import njit

from .._jit import stamp_with_package_sources


def jit(*args, **kw):
    kw.setdefault("cache", True)
    kw.setdefault("error_model", "numpy")
    kw.setdefault("fastmath", False)
    if args and callable(args[0]):
        return stamp_with_package_sources(njit(*args, **kw))
    return lambda f: stamp_with_package_sources(njit(*args, **kw)(f))
