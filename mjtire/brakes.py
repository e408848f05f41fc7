"""Wheel brakes as MuJoCo actuators on the spin hinges.

A brake is an actuator on a wheel's spin hinge whose control is the brake
torque command T >= 0 (N m) and whose force is the torque of a dry-friction
brake: it opposes the spin with up to T and holds a wheel at rest (on a
slope too) without ever driving it.  In MJCF:

    <general name="brake_front_left" joint="front_left_spin" gainprm="0" biastype="user"
             ctrllimited="true" ctrlrange="0 20000"/>

(`BRAKE_XML` holds the attributes; `add_brakes(spec, ...)` adds them to an
MjSpec).  `gainprm="0" biastype="user"`: MuJoCo asks mjtire for the force
(the `mjcb_act_bias` callback, installed with the tires: `mjtire.attach`),
so the force shows in `data.actuator_force`, `actuatorfrc` sensors and
`qfrc_actuator`, and ABS controllers, the quarter car and a user's car all
command `data.ctrl` as on a real car.  Without mjtire installed the brake
exerts nothing.

The law (one-step stick-slip, Karnopp's friction model with a held angle).
At each evaluation, with the hinge's spin w, angle q, the inverse inertia
1/I = (M^-1)_dd of its DOF, the other generalized forces on it f (passive,
including the tire, minus bias, applied, and the hinge's motors) and the
step dt:

    tau_stick = -(w + beta (q - q_hold) / dt) I / dt - f
    tau = tau_stick             if |tau_stick| <= T   (sticks: the spin ends the step at zero)
        = T sign(tau_stick)     otherwise             (slides)

q_hold is the angle at which the wheel stuck (taken afresh at each stick).

tau_stick is the torque that brings the spin to zero within the step (and
returns the wheel, by a fraction beta per step, to the angle where it
stuck, so that a held wheel does not creep).  Clipped to T, the brake
moves the end-of-step spin towards zero and never past it: it never
accelerates a wheel, and a wheel at rest stays at rest while the command
can hold it.  A wheel sliding fast feels exactly -T sign(w), as from
`dof_frictionloss`.  The law is explicit in the coupling (like the tire
force) and needs no model change per step, so two MjData of one model brake
independently.  The held angle is state of the MjData's brake (one `Brake`
per wheel per MjData), advanced once per new `data.time` like the tire;
time going backwards forgets it.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ._hooks import Hook, Installable

BRAKE_XML = 'gainprm="0" biastype="user" ctrllimited="true" ctrlrange="0 20000"'
HOLD_FRACTION = 0.2  # beta: the fraction of the held-angle error corrected per step


def _dispatch_factory(hook: Hook):
    def _dispatch(m, d, i):
        for b in hook.registry.get(d, ()):
            if b.actuator_id == i:
                return b.evaluate(m, d)
        prev = hook.previous
        return prev(m, d, i) if prev is not None else 0.0
    return _dispatch


_HOOK = Hook("act_bias", _dispatch_factory)


def is_brake(m: mujoco.MjModel, a: int) -> bool:
    """An mjtire brake: a joint actuator with zero fixed gain and a user bias."""
    return (int(m.actuator_trntype[a]) == mujoco.mjtTrn.mjTRN_JOINT
            and int(m.actuator_gaintype[a]) == mujoco.mjtGain.mjGAIN_FIXED and m.actuator_gainprm[a, 0] == 0
            and int(m.actuator_biastype[a]) == mujoco.mjtBias.mjBIAS_USER)


def is_motor(m: mujoco.MjModel, a: int) -> bool:
    """A plain torque motor: fixed gain, no bias, no activation dynamics."""
    return (int(m.actuator_gaintype[a]) == mujoco.mjtGain.mjGAIN_FIXED and m.actuator_gainprm[a, 0] != 0
            and int(m.actuator_biastype[a]) == mujoco.mjtBias.mjBIAS_NONE
            and int(m.actuator_dyntype[a]) == mujoco.mjtDyn.mjDYN_NONE)


def joint_actuators(m: mujoco.MjModel, joint_id: int) -> list[int]:
    return [a for a in range(m.nu) if int(m.actuator_trntype[a]) == mujoco.mjtTrn.mjTRN_JOINT
            and int(m.actuator_trnid[a, 0]) == joint_id]


def find_brake(m: mujoco.MjModel, joint_id: int) -> int:
    """The brake actuator on a hinge (-1: none)."""
    found = [a for a in joint_actuators(m, joint_id) if is_brake(m, a)]
    return found[0] if found else -1


def find_motor(m: mujoco.MjModel, joint_id: int) -> int:
    """The drive motor on a hinge (-1: none)."""
    found = [a for a in joint_actuators(m, joint_id) if is_motor(m, a)]
    return found[0] if found else -1


def add_brakes(spec: mujoco.MjSpec, joints, max_torque_Nm: float = 2.0e4, motors: bool = False) -> None:
    """Add a brake (and, with motors=True, a drive motor) on each named hinge of an MjSpec."""
    for j in joints:
        a = spec.add_actuator(name=f"brake_{j}", target=j, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.gainprm[0] = 0.0
        a.biastype = mujoco.mjtBias.mjBIAS_USER
        a.ctrllimited = True
        a.ctrlrange = [0.0, max_torque_Nm]
        if motors:
            mo = spec.add_actuator(name=f"drive_{j}", target=j, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            mo.gainprm[0] = 1.0


class Brake(Installable):
    """The brake law for one brake actuator on one MjData (module docstring).

    `torque_Nm` is the torque of the last evaluation (> 0 opposes forward
    spin, i.e. minus the actuator force for a hinge with gear 1).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, actuator_id: int):
        if not is_brake(model, actuator_id):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator_id)
            raise ValueError(f"actuator {name!r} is not an mjtire brake ({BRAKE_XML})")
        self.model, self.data, self.actuator_id = model, data, int(actuator_id)
        j = int(model.actuator_trnid[actuator_id, 0])
        self.joint_id, self.dof, self.qadr = j, int(model.jnt_dofadr[j]), int(model.jnt_qposadr[j])
        self.gear = float(model.actuator_gear[actuator_id, 0])
        self.motors = [a for a in joint_actuators(model, j) if a != actuator_id and is_motor(model, a)]
        # Views of the model's and the data's arrays, read at each evaluation: an attribute of
        # MjModel / MjData costs 0.1-0.3 us per access, ten of them per step.
        self._opt, self._ctrl, self._qvel, self._qpos = model.opt, data.ctrl, data.qvel, data.qpos
        self._passive, self._bias, self._applied = data.qfrc_passive, data.qfrc_bias, data.qfrc_applied
        self._limited, self._range = model.actuator_ctrllimited, model.actuator_ctrlrange
        self._gear, self._gain = model.actuator_gear, model.actuator_gainprm
        self._unit = np.zeros((1, model.nv))
        self._x = np.zeros((1, model.nv))
        self._installed = False
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._hold: float | None = None  # held angle at the start of the current time
        self._hold_next: float | None = None
        self.torque_Nm = 0.0
        self.sticking = False

    def install(self) -> Brake:
        if not self._installed:
            _HOOK.register(self.data, self)
            self._installed = True
        return self

    def uninstall(self) -> None:
        if self._installed:
            _HOOK.unregister(self.data, self)
            self._installed = False

    @property
    def command_Nm(self) -> float:
        return max(self._command(self.actuator_id), 0.0)

    def _command(self, a: int) -> float:
        """Actuator a's control, clamped to its range when limited."""
        c = self._ctrl.item(a)
        if self._limited[a]:
            lo, hi = self._range[a].tolist()
            c = min(max(c, lo), hi)
        return c

    def evaluate(self, m: mujoco.MjModel, d: mujoco.MjData) -> float:
        """The actuator force (generalized force / gear) for this evaluation (m and d: this
        brake's model and data, as MuJoCo's callback passes them)."""
        t = d.time
        if self._t is None or t != self._t:
            self._hold = None if (self._t is not None and t < self._t) else self._hold_next
            self._t = t
        dof, dt, g = self.dof, self._opt.timestep, self.gear
        T = max(self._command(self.actuator_id), 0.0) * abs(g)  # `command_Nm` without the property's call
        w, q = self._qvel.item(dof), self._qpos.item(self.qadr)
        if T <= 0.0:
            self._hold_next, self.sticking, tau = None, False, 0.0
        else:
            self._unit[0, dof] = 1.0
            mujoco.mj_solveM(m, d, self._x, self._unit)
            self._unit[0, dof] = 0.0
            inertia = 1.0 / self._x.item(0, dof)
            f = self._passive.item(dof) - self._bias.item(dof) + self._applied.item(dof)
            for a in self.motors:
                f += float(self._gear[a, 0]) * float(self._gain[a, 0]) * self._command(a)
            hold = q if self._hold is None else self._hold
            tau_stick = -(w + HOLD_FRACTION * (q - hold) / dt) * inertia / dt - f
            if abs(tau_stick) <= T:
                tau, self.sticking, self._hold_next = tau_stick, True, hold
            else:
                # Sliding: the held angle is taken afresh when it sticks again (holding an older one
                # would pull the wheel back by what it turned meanwhile).
                tau, self.sticking, self._hold_next = math.copysign(T, tau_stick), False, None
        self.torque_Nm = -tau
        return tau / g if g != 0 else 0.0

    def __repr__(self) -> str:
        name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, self.actuator_id)
        return f"Brake({name!r}, installed={self._installed})"
