"""A tire's call around its kernel, compiled: `Tire.advance`'s arithmetic.

`advance_call(call, consts, dt, spin_on, spin_inertia, spin_torque, layout,
tables, out)` advances a tire by dt (s): it counts the body steps due (a
fraction of one is carried over), derives the kernel's inputs from the wheel
state (slip velocities, the accelerations since the last call that stepped,
whether the lateral state is on and the rows mirrored, the column window's
trail, camber's load shift), runs `lattice.kernels.advance` and takes its
output (time, roll, the mean force, the energies).  `call` (CALL_SIZE
floats, the C_* layout) is the tire's whole per-call state; `consts`
(CONST_SIZE, the P_* layout) its fixed numbers; `layout` and `tables` the
kernel's arrays (`Tire._bind_kernel_groups`).  The outcome is written to
call[C_CODE] (CALL_*), where a caller that ran many calls at once
(`mjtire.parallel.run_calls`) finds it.

The operations are those of the Python they replace, in the same order and
without contraction (no fastmath), so that the results carry the same bits:
the Python took 13-15 us a call of the quarter car's 1 ms step, besides the
kernel.  `Tire.advance` dispatches it from Python as it dispatched the
kernel; the element's compiled step (`mjtire.element_step`) calls it from
compiled code.
"""

from __future__ import annotations

import math

from ._jit import njit
from .footprint import length_scale
from .lattice import kernels as K

# The tire's per-call state (`Tire`'s properties read and write it).
C_T, C_STEP, C_ROLL, C_REMAINDER = 0, 1, 2, 3
C_VX, C_VY, C_OMEGA, C_LOAD, C_SPIN, C_CAMBER = 4, 5, 6, 7, 8, 9  # the synchronized WheelState
C_HAS_PREV, C_PREV_VX, C_PREV_VY, C_PREV_OMEGA = 10, 11, 12, 13  # the wheel at the last call that stepped
C_ALPHA, C_OMEGA_END, C_LATERAL, C_MIRRORING = 14, 15, 16, 17
C_FX, C_FY, C_FZ, C_MZ, C_ROAD_FX, C_ROAD_FY = 18, 19, 20, 21, 22, 23  # TireForce
C_RIM_WORK, C_FRICTION_WORK, C_DAMPING_WORK = 24, 25, 26  # EnergyLedger
C_CONTACT_COLUMNS, C_SLIDING_FRACTION, C_CODE = 27, 28, 29
CALL_SIZE = 30

# The tire's fixed numbers.
P_BODY_DT, P_BODY_SUBSTEPS, P_DT, P_RADIUS, P_PRESSURE, P_AREA_PER_L = 0, 1, 2, 3, 4, 5
P_TREAD_WIDTH, P_PITCH, P_DECAY_TIME, P_TRAIL_DECAYS, P_CIRCUMFERENCE = 6, 7, 8, 9, 10
P_CAMBER_TRANSFER, P_RADIAL_STIFFNESS, P_LATERAL_ON, P_MIRROR_ROUND_OFF = 11, 12, 13, 14
CONST_SIZE = 15

CALL_OK, CALL_BAD_DT, CALL_KERNEL_ERROR, CALL_FORCE_NON_FINITE = 0, 1, 2, 3
"""call[C_CODE] after a call: done; dt not a non-negative number (nothing done); the
kernel went non-finite (out's OUT_ERR_* say where; time and roll stay at the call's
start); the mean force came out non-finite (time at the call's end)."""


@njit
def surface_table_ids(road_ids, T_bin, n_grid, surface):
    """surface = road_ids * n_grid + T_bin: the friction table under each road-surface
    probe, for a tire whose laws are families over a T0 grid of n_grid nodes."""
    for i in range(road_ids.shape[0]):
        for k in range(road_ids.shape[1]):
            surface[i, k] = road_ids[i, k] * n_grid + T_bin[i, k]


@njit(fastmath=False, _nrt=False)  # contraction would change the bits
def advance_call(call, consts, dt, spin_on, spin_inertia, spin_torque, layout, tables, out):
    """Advance the tire of `call` by dt (module docstring); spin_on: integrate the
    wheel's spin with it (`SpinCoupling`: inertia kg m^2, every other torque N m)."""
    if not (dt >= 0 and math.isfinite(dt)):
        call[C_CODE] = CALL_BAD_DT
        return
    call[C_CODE] = CALL_OK
    body_dt = consts[P_BODY_DT]
    total = call[C_REMAINDER] + dt
    n_body = int(total / body_dt + 1e-9)
    call[C_REMAINDER] = total - n_body * body_dt
    if n_body == 0:
        return
    vx, vy, omega = call[C_VX], call[C_VY], call[C_OMEGA]
    R = consts[P_RADIUS]
    v_R = omega * R
    vsx, vsy = vx - v_R, vy
    if call[C_HAS_PREV] == 0.0 or dt == 0:
        ax = ay = alpha = 0.0
    else:
        ax, ay = (vx - call[C_PREV_VX]) / dt, (vy - call[C_PREV_VY]) / dt
        alpha = (omega - call[C_PREV_OMEGA]) / dt
    if spin_on:
        alpha = call[C_ALPHA]  # the spin's own, from the last body step
    call[C_HAS_PREV], call[C_PREV_VX], call[C_PREV_VY], call[C_PREV_OMEGA] = 1.0, vx, vy, omega
    load = max(call[C_LOAD], 0.0)
    L = length_scale(load, consts[P_PRESSURE], consts[P_AREA_PER_L])
    spin_n, camber = call[C_SPIN], call[C_CAMBER]
    mirroring = call[C_MIRRORING] != 0.0
    if call[C_LATERAL] == 0.0:
        # Straight running needs no lateral state until something moves sideways by more
        # than round-off: in a car, vy and the yaw rate are never exactly zero.
        reach = max(L, 0.5 * consts[P_TREAD_WIDTH])
        if max(abs(vsy), abs(ay) * dt, abs(spin_n) * reach) > consts[P_LATERAL_ON]:
            call[C_LATERAL] = 1.0
        elif mirroring:
            if abs(spin_n) * reach <= consts[P_MIRROR_ROUND_OFF]:
                spin_n = 0.0
            if abs(camber) <= consts[P_MIRROR_ROUND_OFF]:
                camber = 0.0
    # Columns are integrated from a pitch ahead of the footprint (a fresh one
    # starts at rest on the body) to a few pitches, or as many decay times of
    # their first mode as the tread asks for, behind it.
    pitch = consts[P_PITCH]
    trail = abs(v_R) * consts[P_DECAY_TIME] * consts[P_TRAIL_DECAYS]
    relax = min(max(2.0 * pitch, trail), 0.25 * consts[P_CIRCUMFERENCE])
    # Camber: the rim tilted by it compresses a carcass of radial stiffness
    # k_r (uniform across the width) by F_N / k_r + y sin(camber); the
    # rows' loads follow that, times the transfer factor.
    load_grad = 0.0
    if camber != 0.0 and load > 0.0:
        load_grad = consts[P_CAMBER_TRANSFER] * math.sin(camber) * consts[P_RADIAL_STIFFNESS] / load
    inertia = spin_inertia if spin_on else 0.0  # (no conditional inside a starred call: numba)
    torque = spin_torque if spin_on else 0.0
    nd = 2 if call[C_LATERAL] != 0.0 else 1
    K.advance(n_body, int(consts[P_BODY_SUBSTEPS]), consts[P_DT], *layout, L, *tables,
              relax, pitch, vsx, vsy, ax, ay, v_R, spin_n, load, load_grad, inertia, torque,
              R, alpha, call[C_ROLL], int(call[C_STEP]), nd, mirroring, out)
    if out[K.OUT_ERROR] != K.ERR_NONE:
        call[C_CODE] = CALL_KERNEL_ERROR
        return
    call[C_T] = call[C_T] + n_body * body_dt
    call[C_ROLL], call[C_STEP] = out[K.OUT_ROLL], out[K.OUT_STEP]
    call[C_OMEGA_END], call[C_ALPHA] = out[K.OUT_OMEGA], out[K.OUT_ALPHA]
    call[C_FX], call[C_FY], call[C_FZ], call[C_MZ] = out[K.OUT_RIM_X], out[K.OUT_RIM_Y], load, out[K.OUT_MZ]
    call[C_ROAD_FX], call[C_ROAD_FY] = out[K.OUT_ROAD_X], out[K.OUT_ROAD_Y]
    call[C_RIM_WORK] += out[K.OUT_RIM_WORK]
    call[C_FRICTION_WORK] += out[K.OUT_FRICTION_WORK]
    call[C_DAMPING_WORK] += out[K.OUT_DAMPING_WORK]
    call[C_CONTACT_COLUMNS] = out[K.OUT_CONTACT_COLUMNS]
    if out[K.OUT_MIRRORED] == 0.0:
        call[C_MIRRORING] = 0.0
    call[C_SLIDING_FRACTION] = out[K.OUT_SLIDING_FRACTION]
    if not (math.isfinite(call[C_FX]) and math.isfinite(call[C_FY]) and math.isfinite(call[C_MZ])):
        call[C_CODE] = CALL_FORCE_NON_FINITE
