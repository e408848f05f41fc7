"""The one numba policy of mjtire.theory: nopython, cached, numpy error model."""
from numba import njit


def jit(*args, **kw):
    kw.setdefault("cache", True)
    kw.setdefault("error_model", "numpy")
    kw.setdefault("fastmath", False)
    return njit(*args, **kw)
