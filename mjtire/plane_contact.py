"""The wheel disc's contact with a plane, compiled (the road's fast path, `mjtire.road`).

`plane_contact(c, a, n, p, R, out)` is the arithmetic of `SceneRoad`'s plane
case (`plane_hit` adds a scene plane's extent), in the same operations as the
numpy code it replaces, so that its results carry the same bits where
numpy's 3-vector dot product (OpenBLAS's ddot) is the fused chain
fma(x2, y2, fma(x1, y1, x0 y0)), written here with LLVM's fma intrinsic
(measured on a Xeon: every one of 3600 contacts of a braking sedan, axes
and centres perturbed, equal to the numpy code; an AMD EPYC's OpenBLAS
kernel sums plainly, and numpy's answers there differ by an ulp); the
elementwise parts are plain IEEE operations in both.  No
fastmath: contraction would change the bits.  About 0.5 us a call against
8 us for the numpy code.
"""

from __future__ import annotations

import math

import numba
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic


@intrinsic
def _fma(typingctx, x, y, z):
    """x * y + z rounded once (llvm.fma.f64)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        dbl = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(dbl, [dbl, dbl, dbl]), "llvm.fma.f64")
        return builder.call(fn, args)

    return sig, codegen


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _dot3(x0, x1, x2, y0, y1, y2):
    """numpy's x @ y for 3-vectors, bit for bit (module docstring)."""
    return _fma(x2, y2, _fma(x1, y1, x0 * y0))


@numba.njit(cache=True, nogil=True, error_model="numpy")
def plane_contact(c, a, n, p, R, out) -> bool:
    """Contact of the disc (centre c, unit spin axis a, radius R; world frame, m) with the
    plane through p of unit normal n: False when airborne (centre below the plane, axis
    along n, or no depth); else True with out[0:3] the contact point q on the plane (the
    disc's lowest point moved onto it), out[3] the depth R |n - (n.a) a| - h (m, > 0) and
    out[4] the centre's height h = (c - p).n over the plane (m)."""
    h = _dot3(c[0] - p[0], c[1] - p[1], c[2] - p[2], n[0], n[1], n[2])
    na = _dot3(n[0], n[1], n[2], a[0], a[1], a[2])
    w0, w1, w2 = n[0] - na * a[0], n[1] - na * a[1], n[2] - na * a[2]
    nw = math.sqrt(_dot3(w0, w1, w2, w0, w1, w2))
    if nw < 1e-9 or h < 0.0:
        return False
    depth = R * nw - h
    if depth <= 0.0:
        return False
    s = R / nw
    out[0] = c[0] - s * w0 + depth * n[0]
    out[1] = c[1] - s * w1 + depth * n[1]
    out[2] = c[2] - s * w2 + depth * n[2]
    out[3] = depth
    out[4] = h
    return True


@numba.njit(cache=True, nogil=True, error_model="numpy")
def plane_hit(c, a, plane_xpos, plane_xmat, g, size, R, out) -> bool:
    """`plane_contact` with plane g of a scene: its centre plane_xpos[g] and frame
    plane_xmat[g] (MuJoCo's geom_xpos and geom_xmat rows; the normal is the frame's
    z), bounded by its half sizes size[0], size[1] along its x and y (0: unbounded):
    a contact point off the plane's extent is no contact."""
    X, p = plane_xmat[g], plane_xpos[g]
    if not plane_contact(c, a, (X[2], X[5], X[8]), p, R, out):
        return False
    # The point in the plane's frame, (q - p) @ xmat, as numpy's matmul of a row by the frame.
    d0, d1, d2 = out[0] - p[0], out[1] - p[1], out[2] - p[2]
    if size[0] > 0 and abs(_dot3(d0, d1, d2, X[0], X[3], X[6])) > size[0]:
        return False
    return not (size[1] > 0 and abs(_dot3(d0, d1, d2, X[1], X[4], X[7])) > size[1])
