"""The tire element's step around its tire's call, compiled (`mjtire.mujoco_element`).

`element_call(kin, elem, touching, t, inertia, wrench, fields, call, consts,
dt, layout, tables, out)` is the element's module docstring, steps 5 and 6,
from the wheel's kinematics `kin` (`mjtire.wheel_frame`'s KIN_* layout) at
time t (s): the tire's `WheelState` (its camber the frame's negative), the
spin coupling (inertia: the hinge's diagonal of MuJoCo's mass matrix, kg
m^2; the other torques from how the spin changed over the previous step
beyond the tire's own, kept in `elem`, the E_* layout), the tire's call
(`tire_call.advance_call` on the tire's `call`, `consts`, `layout`,
`tables` and `out`, by dt), the world wrench (`wrench`: force, torque and
the point it acts at, 9 floats) and `fields` (`TIRE_FIELDS`).  touching: the
wheel is on the road (the contact point goes to `fields`, else zeros).
Airborne (no load) the wrench is zero.  The outcome goes to elem[E_CODE]
(ELEMENT_*) and the tire's call[C_CODE].

The operations are those of the Python they replace, in the same order and
without contraction, so that the results carry the same bits.  One call
from Python instead of about twenty: the element's glue took 45-55 us of
Python a quarter-car step, besides the kernel; and the call runs without the
GIL, so a car's elements run it in parallel, kernels and glue together
(`mjtire.parallel.run_calls`).
"""

from __future__ import annotations

import math

from ._jit import njit
from .tire_call import (
    C_CAMBER,
    C_CODE,
    C_FX,
    C_FY,
    C_FZ,
    C_LOAD,
    C_MZ,
    C_OMEGA,
    C_SPIN,
    C_VX,
    C_VY,
    CALL_OK,
    P_RADIUS,
    advance_call,
)
from .wheel_frame import (
    KIN_AXIS,
    KIN_CAMBER,
    KIN_CENTRE,
    KIN_CONTACT,
    KIN_HEADING,
    KIN_LEFT,
    KIN_LOAD,
    KIN_NORMAL,
    KIN_OMEGA,
    KIN_SPIN,
    KIN_VX,
    KIN_VY,
)

# The element's own state between steps: the last advance's time, spin and tire torque.
E_HAS_PREV, E_PREV_T, E_PREV_OMEGA, E_PREV_TORQUE, E_CODE = 0, 1, 2, 3, 4
ELEMENT_SIZE = 5

ELEMENT_OK, ELEMENT_WHEEL_NON_FINITE = 0, 1
"""elem[E_CODE] after a call: done (the tire's own outcome in its call[C_CODE]); the
wheel's state is not finite (nothing done)."""

W_FORCE, W_TORQUE, W_POINT = 0, 3, 6  # `wrench`'s three vectors


@njit(fastmath=False, _nrt=False)  # contraction would change the bits
def element_call(kin, elem, touching, t, inertia, wrench, fields, call, consts, dt, layout, tables, out):
    """One element step (module docstring)."""
    vx, vy, omega, load, spin = kin[KIN_VX], kin[KIN_VY], kin[KIN_OMEGA], kin[KIN_LOAD], kin[KIN_SPIN]
    camber = -kin[KIN_CAMBER]  # the tire's camber leans towards its left (l, along the axis)
    if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(omega) and math.isfinite(load)
            and math.isfinite(spin) and math.isfinite(camber)):
        elem[E_CODE] = ELEMENT_WHEEL_NON_FINITE
        return
    elem[E_CODE] = ELEMENT_OK
    call[C_VX], call[C_VY], call[C_OMEGA], call[C_LOAD], call[C_SPIN], call[C_CAMBER] = vx, vy, omega, load, spin, camber
    spin_on, other = load > 0.0, 0.0
    if spin_on and elem[E_HAS_PREV] != 0.0 and t > elem[E_PREV_T]:
        other = inertia * (omega - elem[E_PREV_OMEGA]) / (t - elem[E_PREV_T]) - elem[E_PREV_TORQUE]
    advance_call(call, consts, dt, spin_on, inertia, other, layout, tables, out)
    if call[C_CODE] != CALL_OK:
        return
    fx, fy, fz, mz = 0.0, 0.0, 0.0, 0.0
    if load > 0.0:
        fx, fy, fz, mz = call[C_FX], call[C_FY], call[C_FZ], call[C_MZ]
    R = consts[P_RADIUS]
    elem[E_HAS_PREV], elem[E_PREV_T], elem[E_PREV_OMEGA], elem[E_PREV_TORQUE] = 1.0, t, omega, -R * fx
    hx, hy, hz = kin[KIN_HEADING], kin[KIN_HEADING + 1], kin[KIN_HEADING + 2]
    lx, ly, lz = kin[KIN_LEFT], kin[KIN_LEFT + 1], kin[KIN_LEFT + 2]
    nx, ny, nz = kin[KIN_NORMAL], kin[KIN_NORMAL + 1], kin[KIN_NORMAL + 2]
    wrench[W_FORCE] = fx * hx + fy * lx + fz * nx
    wrench[W_FORCE + 1] = fx * hy + fy * ly + fz * ny
    wrench[W_FORCE + 2] = fx * hz + fy * lz + fz * nz
    wrench[W_TORQUE], wrench[W_TORQUE + 1], wrench[W_TORQUE + 2] = mz * nx, mz * ny, mz * nz
    # w: towards the centre from the contact, in the wheel plane (n less its part along the axis).
    ax, ay, az = kin[KIN_AXIS], kin[KIN_AXIS + 1], kin[KIN_AXIS + 2]
    na = 0.0 + nx * ax + ny * ay + nz * az
    w0, w1, w2 = nx - na * ax, ny - na * ay, nz - na * az
    norm = math.sqrt(0.0 + w0 * w0 + w1 * w1 + w2 * w2)
    scale = R / (norm if not 1e-12 > norm else 1e-12)  # Python's max(norm, 1e-12), NaN included
    wrench[W_POINT] = kin[KIN_CENTRE] - scale * w0
    wrench[W_POINT + 1] = kin[KIN_CENTRE + 1] - scale * w1
    wrench[W_POINT + 2] = kin[KIN_CENTRE + 2] - scale * w2
    for i in range(3):
        fields[i] = wrench[W_FORCE + i]
        fields[3 + i] = wrench[W_TORQUE + i]
        fields[6 + i] = kin[KIN_CONTACT + i] if touching else 0.0
    # The slip as `Tire.slip` gives it.
    v_R = omega * R
    ratio = (vx - v_R) / vx if abs(vx) > 1e-3 else 0.0
    angle = math.atan2(vy, abs(vx)) if abs(vx) + abs(vy) > 1e-3 else 0.0
    fields[9], fields[10], fields[11], fields[12] = fx, fy, fz, mz
    fields[13], fields[14], fields[15] = ratio, angle, 1.0 if fz > 0 else 0.0
