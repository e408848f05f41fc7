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

numba keys a cached function by a hash of its own file's content only
(numba 0.68; numba/numba#8396 to widen that is not merged), while a function
inlined or called from another file is baked into the cached machine code:
the friction solve (`friction.sliding_speed`, inlined into
`lattice.kernels`) edited alone, in a checkout or by an upgrade over an old
cache, left the kernels running the old solve.  `njit` therefore stamps each
cached function's index with a hash of every compiled source file of its
package as well (`stamp_with_package_sources`): an edit to any of them
recompiles them all on their next call (the kernels take about 30 s).
"""

import functools
import hashlib
import re
import sys
from pathlib import Path

import numba
import numpy as np

FASTMATH = {"contract", "nsz", "arcp"}


_USES_NUMBA = re.compile(rb"^(import numba|from numba|from \S*_jit import)", re.M)


@functools.cache
def _sources_digest(package_dir: str) -> str:
    """sha256 over the package's .py files that import numba or a `_jit` policy (path and
    content, in path order): the files whose code numba compiles."""
    h = hashlib.sha256()
    root = Path(package_dir)
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if _USES_NUMBA.search(text):
            h.update(path.relative_to(root).as_posix().encode() + b"\0" + text + b"\0")
    return h.hexdigest()


def stamp_with_package_sources(dispatcher):
    """Make the cache of a numba dispatcher stale whenever a compiled source file of its
    function's top-level package changes (module docstring).  Returns the dispatcher."""
    index = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    if index is None or not hasattr(index, "_source_stamp"):
        return dispatcher  # not cached, or numba's internals moved: its own stamp only
    package = sys.modules.get(dispatcher.py_func.__module__.partition(".")[0])
    where = getattr(package, "__file__", None)
    if where is not None:
        index._source_stamp = (index._source_stamp, _sources_digest(str(Path(where).parent)))
    return dispatcher


def njit(fn=None, **kw):
    opts = dict(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
    opts.update(kw)
    if fn is None:
        return lambda f: stamp_with_package_sources(numba.njit(**opts)(f))
    return stamp_with_package_sources(numba.njit(**opts)(fn))


def entry_point(dispatcher, args):
    """The compiled entry of a numba dispatcher for the types of `args`, as the dispatcher
    would pick it (loaded from numba's cache, or compiled, on first use).

    A dispatcher types every argument on every call before it enters the machine code:
    for the tire's step (`element_step.element_call`: 13 arguments, 65 arrays among them
    in two tuples) that took 3-6 us a call, half of what the call cost besides its work.
    The entry only unboxes them.  It checks no more than each array's item size, so a
    caller may call it only with arguments of the types it was taken for: the arrays a
    tire or an element binds once, Python floats and bools.
    """
    return dispatcher.compile(tuple(argument_type(dispatcher, a) for a in args))


def argument_type(dispatcher, value):
    """`dispatcher.typeof_pyval(value)`, numba's type of an argument, with the arrays'
    types (and the tuples of them) built from their dtype, dimensions, layout and
    writeability as numba's `typeof` builds them, but once for each such kind: numba
    typed the 57 arrays of a tire's step in about 1 ms, twelve times over a car's start."""
    if type(value) is np.ndarray:
        flags = value.flags
        layout = "C" if flags.c_contiguous else ("F" if flags.f_contiguous else "A")
        return _array_type(value.dtype, value.ndim, layout, not flags.writeable)
    if type(value) is tuple:
        return numba.types.BaseTuple.from_types([argument_type(dispatcher, v) for v in value], tuple)
    return dispatcher.typeof_pyval(value)


@functools.cache
def _array_type(dtype, ndim: int, layout: str, readonly: bool):
    return numba.types.Array(numba.np.numpy_support.from_dtype(dtype), ndim, layout, readonly=readonly)


def shared_entry(entries, dispatcher):
    """The entry that every one of `entries` (`entry_point`s of `dispatcher`) is, for one
    function to run a batch of calls with; the dispatcher itself where they differ."""
    first = entries[0] if entries else None
    return first if first is not None and all(e is first for e in entries) else dispatcher
