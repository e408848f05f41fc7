"""The one numba policy of the package.

`cache=True` so that a second process starts in milliseconds; `fastmath` is
limited to contraction and reassociation so that `math.isfinite` checks keep
working inside the kernels (they stop a run that goes non-finite).
"""

import numba

FASTMATH = {"contract", "reassoc", "nsz", "arcp"}


def njit(fn=None, **kw):
    opts = dict(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
    opts.update(kw)
    if fn is None:
        return lambda f: numba.njit(**opts)(f)
    return numba.njit(**opts)(fn)
