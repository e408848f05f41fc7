"""The road's answer from its rays, compiled (`mjtire.road.SceneRoad`'s ray casts, `mjtire.surfaces`' probes).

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

The road-surface probes (`mjtire.surfaces.SurfaceLookup`) go the same way:
`probe_directions` aims the rays at the tread rows' ends or at every probe
of the rows across a boundary, `surfaces_from_ends` and `surfaces_of_rows`
read the surfaces off their hits: 20 us a step on one surface (70 with
numpy), 42 us straddling a boundary (134).
"""

from __future__ import annotations

import math

from ._jit import njit
from .plane_contact import _dot3, plane_contact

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
        # The disc on the hit's tangent plane (a hit from outside has the centre above it).
        # The centre ray's direction dirs[0] is u itself (`fan_directions`: cos 0 = 1, sin 0 = 0).
        p = (c[0] + dist[0] * dirs[0, 0], c[1] + dist[0] * dirs[0, 1], c[2] + dist[0] * dirs[0, 2])
        if not plane_contact(c, a, (n0, n1, n2), p, R, out):
            return ANSWER_AIRBORNE
        depth, h = out[3], out[4]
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


@njit(fastmath=False)
def probe_directions(c, q, h, l, xs, ys, rows, ends, vec) -> float:
    """Unit directions from the wheel centre c to the road-surface probes (`mjtire.surfaces`)
    into vec (flat, 3 per ray); returns the cast's cutoff, 1.5 times the farthest probe's
    distance plus 0.1 m.  A probe of tread row j lies at q + ys[j] l + x h (q the contact,
    h and l the heading and left in the road's plane, ys the rows' y): with `ends` the two
    ends of every row (x = xs[0], then xs[-1]: trailing ends, then leading ends), else
    every x of xs in the rows listed in `rows`."""
    n = 0
    far = 0.0
    n_rows = ys.shape[0] if ends else rows.shape[0]
    for half in range(2 if ends else 1):
        for i in range(n_rows):
            j = i if ends else rows[i]
            r0, r1, r2 = q[0] + ys[j] * l[0], q[1] + ys[j] * l[1], q[2] + ys[j] * l[2]
            for p in range(1 if ends else xs.shape[0]):
                x = (xs[0] if half == 0 else xs[-1]) if ends else xs[p]
                v0, v1, v2 = r0 + x * h[0] - c[0], r1 + x * h[1] - c[1], r2 + x * h[2] - c[2]
                dist = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
                vec[3 * n], vec[3 * n + 1], vec[3 * n + 2] = v0 / dist, v1 / dist, v2 / dist
                far = max(far, dist)
                n += 1
    return 1.5 * far + 0.1


@njit(fastmath=False)
def surfaces_from_ends(gid, surface_of, ids, split) -> int:
    """After the rows' ends are cast (`probe_directions` with ends): a row whose two ends
    hit the same surface (`surface_of` per geom; no hit: 0, the tire's own) takes it at
    every probe of ids (rows, probes); the others, across a boundary, are listed in
    split, and their number returned."""
    ny = ids.shape[0]
    n_split = 0
    for j in range(ny):
        g0, g1 = gid[j], gid[ny + j]
        s0 = surface_of[g0] if g0 >= 0 else 0
        s1 = surface_of[g1] if g1 >= 0 else 0
        if s0 == s1:
            ids[j, :] = s0
        else:
            split[n_split] = j
            n_split += 1
    return n_split


@njit(fastmath=False)
def surfaces_of_rows(gid, surface_of, ids, rows):
    """After every probe of the listed rows is cast: each probe's surface into ids."""
    n_p = ids.shape[1]
    for i in range(rows.shape[0]):
        for p in range(n_p):
            g = gid[i * n_p + p]
            ids[rows[i], p] = surface_of[g] if g >= 0 else 0
