"""The one numba policy of the package.

`cache=True` so that a second process starts in milliseconds.  `fastmath` is
limited to contraction (fused multiply-add), signed zeros and reciprocals:
without `nnan`/`ninf` the `math.isfinite` checks keep working inside the
kernels (they stop a run that goes non-finite), and without `reassoc` a
kernel compiled afresh and the same kernel loaded from numba's cache give
the same bits (with it they differed by ~1e-13 relative, so a sweep's
workers disagreed with their parent on a cold cache).

The tire's two outer kernels (`lattice.kernels.advance` and `tread_step`)
are compiled with numba's `_nrt=False`: no reference counting of the arrays
they pass on and index, whose atomic increments took 17 % of the tire's time
(perf).  That is safe only for code that allocates no array and returns
none: the caller's arrays then outlive every use.

numba keys a cached function by its own file's time stamp: the friction
solve (`friction.sliding_speed`, inlined into `lattice.kernels`) edited
alone leaves the kernels' cache as it was.  After editing code that a
kernel inlines from another file, touch the kernel's file (or clear the
`__pycache__` folders); an installed or freshly cloned package has no such
cache.
"""

import numba

FASTMATH = {"contract", "nsz", "arcp"}


def njit(fn=None, **kw):
    opts = dict(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
    opts.update(kw)
    if fn is None:
        return lambda f: numba.njit(**opts)(f)
    return numba.njit(**opts)(fn)
