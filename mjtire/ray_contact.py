"""The road's answer from its rays, compiled (`mjtire.road.SceneRoad`'s ray casts).

`fan_directions(up, a, cos, sin, dirs)` lays the centre ray and the fan
rays out in the wheel plane (the module docstring of `mjtire.road`, step
1-2); after MuJoCo has cast them (`mj_multiRay`), `ray_answer(...)` picks
the contact: the centre ray's tangent plane, or a fan ray that sticks out
further, or none, or asks for the cast again along a new normal.  Both do
the numpy arithmetic they replace in its operations, without contraction,
with 3-vector dot products as the fused chain `plane_contact._dot3` (numpy's
own dot on a machine whose OpenBLAS kernel fuses them; on one that sums
them plainly numpy's answers differ by an ulp or two, and these are the
same on every machine).  A query on a box road takes 10-13 us, of which
`mj_multiRay` is 4.4, against 72 us with numpy on the 7-element arrays.
"""

from __future__ import annotations

import math

from ._jit import njit
from .plane_contact import _dot3

RECAST_RAD = 1e-3
"""A centre normal this far from the cast direction is cast again."""
SLOPE_CHANGE_RAD = math.radians(45.0)
"""A fan ray's surface tilted less than this from the last normal is a slope (cast again), not an edge."""

ANSWER_AIRBORNE, ANSWER_RECAST, ANSWER_CENTRE, ANSWER_FAN = 0, 1, 2, 3
"""`ray_answer`'s outcomes."""


@njit(fastmath=False)
def fan_directions(up, a, cos, sin, dirs) -> bool:
    """dirs (n, 3) = cos[i] u + sin[i] f: u = -(up - (up.a) a) / |...| the wheel's down
    direction in its plane (towards the road of normal `up`), f = a x (-u) its forward
    direction.  False (dirs untouched) when the spin axis a lies along `up`."""
    s = _dot3(up[0], up[1], up[2], a[0], a[1], a[2])
    w0, w1, w2 = up[0] - s * a[0], up[1] - s * a[1], up[2] - s * a[2]
    nw = math.sqrt(_dot3(w0, w1, w2, w0, w1, w2))
    if nw < 1e-9:
        return False
    w0, w1, w2 = w0 / nw, w1 / nw, w2 / nw
    f0, f1, f2 = a[1] * w2 - a[2] * w1, a[2] * w0 - a[0] * w2, a[0] * w1 - a[1] * w0
    for i in range(dirs.shape[0]):
        dirs[i, 0] = cos[i] * -w0 + sin[i] * f0
        dirs[i, 1] = cos[i] * -w1 + sin[i] * f1
        dirs[i, 2] = cos[i] * -w2 + sin[i] * f2
    return True


@njit(fastmath=False)
def all_road(gid, is_road) -> bool:
    """Whether every ray that hit something hit the road (no geom of the car's own to pass through)."""
    for g in gid:
        if g >= 0 and not is_road[g]:
            return False
    return True


@njit(fastmath=False)
def ray_answer(c, a, R, up, dirs, gid, dist, nrm, first_cast, out) -> int:
    """The contact of a wheel (centre c, spin axis a, radius R) from its cast rays (dirs
    (n, 3), ray 0 the centre one; gid, dist, nrm (n, 3) what they hit: geom, distance,
    surface normal), `up` the normal they were cast along.  The ray reaching deepest
    into the disc (R - dist, rays hitting a geom from inside left out) wins:

    - none reaching into it: ANSWER_AIRBORNE;
    - the centre ray: its hit's tangent plane, depth R |n - (n.a) a| - h (h the
      centre's height over it; no depth: airborne), the contact the disc's lowest
      point moved onto the plane: ANSWER_CENTRE, out = (q, n, depth, h, ray 0);
      on the first cast, a normal more than RECAST_RAD from `up` asks for the cast
      again along it: ANSWER_RECAST, out[3:6] the normal;
    - a fan ray: its hit, the load along the ray towards the centre: ANSWER_FAN,
      out = (q, -ray, R - dist, dist, k); on the first cast, its surface tilted
      between RECAST_RAD and SLOPE_CHANGE_RAD from `up` is a slope: ANSWER_RECAST
      along its normal.

    out (9): contact point, normal, depth, height, ray."""
    best, k = -math.inf, 0
    for i in range(gid.shape[0]):
        r = R - dist[i] if gid[i] >= 0 else -math.inf
        if _dot3(nrm[i, 0], nrm[i, 1], nrm[i, 2], dirs[i, 0], dirs[i, 1], dirs[i, 2]) > 0:
            r = -math.inf  # hit from inside a geom: no road under the wheel
        if r > best:
            best, k = r, i
    if not best > 0.0:
        return ANSWER_AIRBORNE
    n0, n1, n2 = nrm[k, 0], nrm[k, 1], nrm[k, 2]
    if k == 0:
        if first_cast and _dot3(n0, n1, n2, up[0], up[1], up[2]) < math.cos(RECAST_RAD):
            out[3], out[4], out[5] = n0, n1, n2
            return ANSWER_RECAST
        # u = -w, w the unit down direction's negative in the wheel plane (`fan_directions`).
        p0, p1, p2 = c[0] + dist[0] * dirs[0, 0], c[1] + dist[0] * dirs[0, 1], c[2] + dist[0] * dirs[0, 2]
        h = _dot3(c[0] - p0, c[1] - p1, c[2] - p2, n0, n1, n2)
        s = _dot3(n0, n1, n2, a[0], a[1], a[2])
        w0, w1, w2 = n0 - s * a[0], n1 - s * a[1], n2 - s * a[2]
        nw = math.sqrt(_dot3(w0, w1, w2, w0, w1, w2))
        depth = R * nw - h if nw > 1e-9 else -1.0
        if depth <= 0.0:
            return ANSWER_AIRBORNE
        g = R / nw
        out[0], out[1], out[2] = c[0] - g * w0 + depth * n0, c[1] - g * w1 + depth * n1, c[2] - g * w2 + depth * n2
        out[3], out[4], out[5] = n0, n1, n2
        out[6], out[7], out[8] = depth, h, 0.0
        return ANSWER_CENTRE
    cos_tilt = _dot3(n0, n1, n2, up[0], up[1], up[2])
    tilt = math.acos(max(-1.0, min(1.0, cos_tilt)))
    if first_cast and RECAST_RAD < tilt < SLOPE_CHANGE_RAD:
        out[3], out[4], out[5] = n0, n1, n2
        return ANSWER_RECAST
    for i in range(3):
        out[i] = c[i] + dist[k] * dirs[k, i]
        out[3 + i] = -dirs[k, i]
    out[6], out[7], out[8] = best, dist[k], float(k)
    return ANSWER_FAN
