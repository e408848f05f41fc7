"""The wheel's frame, velocities and radial load over the road, compiled (`mjtire.mujoco_element`).

`wheel_frame(c, a, w6, n, q, depth, h, in_contact, k, cd, out)` is the
element's kinematics (its module docstring, steps 3-4) from the wheel's
centre c, spin axis a, velocity w6 = (angular; linear) over the road and
the road's answer (normal n, contact point q, the tire's compression depth
and the centre's height h): the heading a x n / |a x n|, the left n x
heading, the camber asin(a . n), the velocities along them, the spin over the road, and
the normal force of the radial spring (k, N/m) and damper (cd, N s/m) on
the compression.  `wheel_over_plane` is the same after the plane's contact
(`plane_contact.plane_hit`), in one call: the road's fast path.

Both write `out` (KIN_SIZE floats, the KIN_* layout, `WheelKinematics`'s
fields in its order) in the operations of the Python they replace, in the
same order and without contraction (no fastmath), so that the results
carry the same bits: the element's kinematics took 11.3 us of Python a
call, and take 5.9 us with these (a call of about 1.3 us; the rest is
MuJoCo's velocity, the views and the record).
"""

from __future__ import annotations

import math

from ._jit import njit
from .plane_contact import plane_hit

KIN_CENTRE, KIN_HEADING, KIN_LEFT, KIN_AXIS = 0, 3, 6, 9
KIN_VX, KIN_VY, KIN_VZ, KIN_OMEGA, KIN_CAMBER, KIN_HEIGHT = 12, 13, 14, 15, 16, 17
KIN_COMPRESSION, KIN_RATE, KIN_LOAD, KIN_NORMAL, KIN_CONTACT, KIN_SPIN = 18, 19, 20, 21, 24, 27
KIN_SIZE = 28

FRAME_OK, FRAME_AIRBORNE, FRAME_AXIS_ALONG_NORMAL = 1, 0, -1
"""`wheel_over_plane`'s answers (`wheel_frame` gives FRAME_OK or FRAME_AXIS_ALONG_NORMAL)."""


@njit(fastmath=False)  # contraction would change the bits
def wheel_frame(c, a, w6, n, q, depth, h, in_contact, k, cd, out) -> int:
    """Fill `out` (module docstring); FRAME_AXIS_ALONG_NORMAL (out not filled) when
    a x n vanishes.  Airborne (in_contact False) the compression and load are 0."""
    ax, ay, az = a[0], a[1], a[2]
    nx, ny, nz = n[0], n[1], n[2]
    hx, hy, hz = ay * nz - az * ny, az * nx - ax * nz, ax * ny - ay * nx
    nh = math.sqrt(hx * hx + hy * hy + hz * hz)
    if nh < 1e-9:
        return FRAME_AXIS_ALONG_NORMAL
    hx, hy, hz = hx / nh, hy / nh, hz / nh
    lx, ly, lz = ny * hz - nz * hy, nz * hx - nx * hz, nx * hy - ny * hx
    # As Python's max(-1.0, min(1.0, x)) and max(0.0, x), NaN included.
    s = ax * nx + ay * ny + az * nz
    s = s if s < 1.0 else 1.0
    s = s if s > -1.0 else -1.0
    wx, wy, wz, vx, vy, vz = w6[0], w6[1], w6[2], w6[3], w6[4], w6[5]
    comp = depth if in_contact else 0.0
    rate = -(vx * nx + vy * ny + vz * nz)
    fn = 0.0
    if comp > 0:
        f = k * comp + cd * rate
        fn = f if f > 0.0 else 0.0
    for i in range(3):
        out[KIN_CENTRE + i] = c[i]
        out[KIN_AXIS + i] = a[i]
        out[KIN_NORMAL + i] = n[i]
        out[KIN_CONTACT + i] = q[i]
    out[KIN_HEADING], out[KIN_HEADING + 1], out[KIN_HEADING + 2] = hx, hy, hz
    out[KIN_LEFT], out[KIN_LEFT + 1], out[KIN_LEFT + 2] = lx, ly, lz
    out[KIN_VX] = vx * hx + vy * hy + vz * hz
    out[KIN_VY] = vx * lx + vy * ly + vz * lz
    out[KIN_VZ] = -rate
    out[KIN_OMEGA] = wx * ax + wy * ay + wz * az
    out[KIN_CAMBER] = math.asin(s)
    out[KIN_HEIGHT] = h
    out[KIN_COMPRESSION] = comp
    out[KIN_RATE] = rate
    out[KIN_LOAD] = fn
    out[KIN_SPIN] = wx * nx + wy * ny + wz * nz
    return FRAME_OK


@njit(fastmath=False)
def wheel_over_plane(c, a, w6, plane_xpos, plane_xmat, g, size, R, k, cd, up, hit, out) -> int:
    """`wheel_frame` on plane g of a scene (`plane_contact.plane_hit`'s arguments) for a
    wheel of radius R.  In contact the normal `up` (3) becomes the plane's; airborne
    (off the plane's extent, below it, or no depth) the frame takes `up`, the last
    normal, the contact point NaN and the height inf.  `hit` (5) receives the plane's
    contact (`plane_contact`).  Returns FRAME_OK, FRAME_AIRBORNE or
    FRAME_AXIS_ALONG_NORMAL."""
    if plane_hit(c, a, plane_xpos, plane_xmat, g, size, R, hit):
        X = plane_xmat[g]
        up[0], up[1], up[2] = X[2], X[5], X[8]
        return wheel_frame(c, a, w6, up, hit, hit[3], hit[4], True, k, cd, out)
    hit[0] = hit[1] = hit[2] = math.nan
    answer = wheel_frame(c, a, w6, up, hit, 0.0, math.inf, False, k, cd, out)
    return FRAME_AIRBORNE if answer == FRAME_OK else answer
