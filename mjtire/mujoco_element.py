"""A `Tire` as a MuJoCo force element.

`TireElement(model, data, tire, body="wheel")` attaches a Persson lattice
tire to a wheel body of any MjModel.  Each new simulated time it

1. reads the wheel's pose and velocity (`mj_objectVelocity`, mjOBJ_XBODY:
   world orientation, at the body origin = the wheel centre),
2. derives the wheel frame: spin axis a = the hinge axis in the world;
   heading h = a x z_up normalised (the wheel's forward direction projected
   on the road; a hinge axis pointing left gives h forward); left
   l = z_up x h; camber = asin(a . z_up),
3. computes v_x = v . h, v_y = v . l, Omega = w . a (the spin over the road)
   and the normal force of a radial spring and damper: compression =
   R0 - (height of the wheel centre above the road), R0 the tire's unloaded
   radius, F_N = max(0, k comp + c comp_rate) while comp > 0, else 0 (an
   airborne wheel feels nothing; k, c from `TireParams.radial_*`),
4. calls `tire.synchronize(t, WheelState(...))` and
   `tire.advance(model.opt.timestep, SpinCoupling(I, T))`: the force is the
   tire's mean over the coming step [t, t + dt].  The tire integrates the
   wheel's spin with its own reaction in its body steps (I the hinge's
   diagonal of MuJoCo's mass matrix, T every other torque on the spin,
   taken from how MuJoCo's spin changed over the previous step beyond the
   tire's torque).  MuJoCo then integrates the spin with the mean of that
   same torque and lands where the tire did, so the stiff rim-belt loop is
   closed inside the tire: without it the one-step lag of an explicit force
   rings at 1.5-2 ms steps.
5. adds the wrench to `d.qfrc_passive` with `mj_applyFT` inside the passive
   callback: F = Fx h + Fy l + Fz z_up and torque Mz z_up (world frame, true
   signs), applied at the point R_e below the wheel centre (R_e the tire's
   rolling radius).  That point, not the road surface, is where the rim's
   velocity equals the lattice's slip velocity v_x - Omega R_e, so the power
   the wrench takes from the rim equals the power the lattice absorbs
   (energy-consistent); it lies below the road by the tire's compression
   (about 1-2 cm), which only shifts the lever arm of Fz, zero here.

Rules under MuJoCo's real usage (see shared/notes/mujoco.md):

- One advance per unit of simulated time, keyed on `d.time`: a callback at a
  time already seen (extra `mj_forward`, a paused viewer) re-applies the
  cached wrench without advancing.  Time going backwards (`mj_resetData`, a
  rewind) resets the tire to the undeformed state.  A rewind that should keep
  the tire's history must also `tire.set_state(...)` and `element.restore(...)`.
- RK4 is refused (`TireElementError`): it calls the passive callback four
  times per step at intermediate states; the lattice cannot be advanced
  consistently by it.  Euler, implicit and implicitfast work (implicit
  integrators ignore the derivatives of this force, MuJoCo issue #2433).
- The wheel's own contact must be off.  By default a wheel geom that can
  collide (contype or conaffinity non-zero) is refused with a message naming
  it; `native_contact="disable"` switches those geoms off in the model instead.
- Callbacks are process-global: one dispatcher serves every element, looked up
  per MjData in a weak registry, so several tires in one model and several
  MjData in one process never interfere.  The dispatcher chains to the passive
  callback that was set before it, and the last `uninstall()` restores it (the
  style of dm_control's `callback_context`).  Compile models before
  installing: MuJoCo's compiler fails while a Python callback is installed.
- `model.opt.timestep` must be an integer multiple of the tire's body step
  (`tire.body_dt`, 5e-4 s by default) or an integer fraction of it (the
  tire then advances every few MuJoCo steps and holds its force between),
  and at most MAX_TIMESTEP_S (the longest step verified by the tests).
- A copied MjData (`copy.copy(d)`) is not registered: it gets no tire force
  unless an element is created for it.

`element.last` is an `ElementState` (frozen): time, kinematics, slip, the
wheel-frame `TireForce` and the world wrench applied, for logging.
"""

from __future__ import annotations

import contextlib
import math
import weakref
from dataclasses import dataclass

import mujoco
import numpy as np

from .tire import Slip, SpinCoupling, Tire, TireError, TireForce, WheelState

_Z = np.array([0.0, 0.0, 1.0])


MAX_TIMESTEP_S = 2e-3
"""The longest MuJoCo step the coupling is verified at (tests/test_coupling.py)."""


class TireElementError(ValueError):
    """The model or its options cannot carry the tire (the message says what to change)."""


@dataclass(frozen=True)
class WheelKinematics:
    """What the element read from MuJoCo at time t_s (world frame unless said).

    centre_m: wheel centre; heading, left, axis: unit vectors; v_x_mps, v_y_mps:
    centre velocity along heading and left; v_z_mps: vertical; omega_radps:
    spin about the axis over the road; camber_rad; height_m: centre height over
    the road; compression_m, compression_rate_mps; normal_load_N.
    """

    t_s: float
    centre_m: tuple[float, float, float]
    heading: tuple[float, float, float]
    left: tuple[float, float, float]
    axis: tuple[float, float, float]
    v_x_mps: float
    v_y_mps: float
    v_z_mps: float
    omega_radps: float
    camber_rad: float
    height_m: float
    compression_m: float
    compression_rate_mps: float
    normal_load_N: float

    @property
    def v_c_mps(self) -> float:
        return math.hypot(self.v_x_mps, self.v_y_mps)

    @property
    def slip_angle_rad(self) -> float:
        """theta = atan2(v_y, v_x) (0 below 1 mm/s)."""
        return math.atan2(self.v_y_mps, self.v_x_mps) if self.v_c_mps > 1e-3 else 0.0


@dataclass(frozen=True)
class ElementState:
    """The last wrench and what it came from (for logging; immutable)."""

    t_s: float
    kinematics: WheelKinematics
    slip: Slip
    force: TireForce
    force_world_N: tuple[float, float, float]
    torque_world_Nm: tuple[float, float, float]
    point_world_m: tuple[float, float, float]


# -- the process-global dispatcher ------------------------------------------

_registry: weakref.WeakKeyDictionary[mujoco.MjData, list[TireElement]] = weakref.WeakKeyDictionary()
_previous_callback = None
_installed_count = 0


def _dispatch(m, d):
    if _previous_callback is not None:
        _previous_callback(m, d)
    for el in _registry.get(d, ()):
        el._on_passive(m, d)


def _acquire() -> None:
    global _previous_callback, _installed_count
    if _installed_count == 0:
        current = mujoco.get_mjcb_passive()
        _previous_callback = None if current is _dispatch else current
        mujoco.set_mjcb_passive(_dispatch)
    _installed_count += 1


def _release() -> None:
    global _previous_callback, _installed_count
    _installed_count -= 1
    if _installed_count == 0:
        if mujoco.get_mjcb_passive() is _dispatch:
            mujoco.set_mjcb_passive(_previous_callback)
        _previous_callback = None


def installed_elements(data: mujoco.MjData) -> list[TireElement]:
    """The elements currently installed on this MjData."""
    return list(_registry.get(data, ()))


class TireElement:
    """A Tire on a wheel body of an MjModel (see the module docstring).

    body: the wheel body's name; its origin must be the wheel centre.
    hinge: the spin hinge's name (default: the body's only hinge joint).
    road_height_m: the road plane z = road_height_m.
    native_contact: "refuse" (default) or "disable" for wheel geoms that collide.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, tire: Tire, body: str = "wheel",
                 hinge: str | None = None, road_height_m: float = 0.0, native_contact: str = "refuse"):
        self.model, self.data, self.tire = model, data, tire
        self.road_height_m = float(road_height_m)
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
        if bid < 0:
            names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(1, model.nbody)]
            raise TireElementError(f"model has no body named {body!r} (bodies: {', '.join(n or '?' for n in names)})")
        self.body, self.body_id = body, bid
        self.hinge, self.joint_id = self._find_hinge(hinge)
        self._check_contact(native_contact)
        self._check_options()
        self._k = float(tire.params.radial_stiffness_N_per_m)
        self._c = float(tire.params.radial_damping_Ns_per_m)
        self._r0 = float(tire.params.lattice.radius_m)
        self._t_seen: float | None = None
        self._wrench = (np.zeros(3), np.zeros(3), np.zeros(3))
        self._spin_prev: tuple[float, float, float] | None = None  # (t, omega, tire torque) of the last advance
        dof = int(model.jnt_dofadr[self.joint_id])
        self._m_diag = int(model.M_rowadr[dof] + model.M_rownnz[dof] - 1)  # the hinge's diagonal in data.M (CSR, lower)
        self.last: ElementState | None = None
        self.advances = 0
        self._installed = False
        self._vel6 = np.zeros(6)

    # -- checks ------------------------------------------------------------
    def _find_hinge(self, hinge):
        m = self.model
        if hinge is not None:
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, hinge)
            if jid < 0:
                raise TireElementError(f"model has no joint named {hinge!r}")
            if m.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE:
                raise TireElementError(f"joint {hinge!r} is not a hinge")
            if m.jnt_bodyid[jid] != self.body_id:
                raise TireElementError(f"hinge {hinge!r} does not belong to body {self.body!r}")
            return hinge, jid
        hinges = [j for j in range(m.njnt) if m.jnt_bodyid[j] == self.body_id and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        if len(hinges) != 1:
            raise TireElementError(f"body {self.body!r} has {len(hinges)} hinge joints; name the spin hinge with hinge=")
        j = hinges[0]
        return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j), j

    def _check_contact(self, mode: str) -> None:
        if mode not in ("refuse", "disable"):
            raise TireElementError(f"native_contact must be 'refuse' or 'disable', got {mode!r}")
        m = self.model
        for g in range(m.ngeom):
            if m.geom_bodyid[g] != self.body_id or (m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0):
                continue
            if mode == "disable":
                m.geom_contype[g] = 0
                m.geom_conaffinity[g] = 0
            else:
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"#{g} (unnamed)"
                raise TireElementError(
                    f"wheel body {self.body!r} geom {name} has native contact on (contype={m.geom_contype[g]}, "
                    f"conaffinity={m.geom_conaffinity[g]}); set contype=\"0\" conaffinity=\"0\" on it, or pass "
                    f"native_contact='disable'")

    def _check_options(self) -> None:
        m = self.model
        if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise TireElementError("the RK4 integrator is not supported by the tire element (it evaluates the "
                                   "passive force at four intermediate states); use Euler, implicit or implicitfast")
        dt, body_dt = m.opt.timestep, self.tire.body_dt
        if dt > MAX_TIMESTEP_S * (1 + 1e-9):
            raise TireElementError(f"model.opt.timestep = {dt:g} s is longer than the largest verified step "
                                   f"{MAX_TIMESTEP_S:g} s for the tire coupling")
        n = dt / body_dt
        if not (abs(n - round(n)) <= 1e-6 * n and round(n) >= 1) and abs(1 / n - round(1 / n)) > 1e-6 / n:
            raise TireElementError(f"model.opt.timestep = {dt:g} s must be an integer multiple or fraction of the tire's "
                                   f"body step {body_dt:g} s (tire dt_s * body_substeps), e.g. "
                                   f"{max(round(n), 1) * body_dt:g} s")
        if m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_SPRING and m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_DAMPER:
            raise TireElementError("springs and dampers are both disabled: MuJoCo then skips the passive callback "
                                   "that applies the tire force")

    # -- installation ------------------------------------------------------
    def install(self) -> TireElement:
        """Register on self.data and make sure the dispatcher is the passive callback."""
        if self._installed:
            return self
        self._check_options()
        _acquire()
        _registry.setdefault(self.data, []).append(self)
        self._installed = True
        return self

    def uninstall(self) -> None:
        if not self._installed:
            return
        lst = _registry.get(self.data, [])
        if self in lst:
            lst.remove(self)
        if not lst:
            _registry.pop(self.data, None)
        self._installed = False
        _release()

    @contextlib.contextmanager
    def installed(self):
        """`with element.installed(): mj_step(...)`; uninstalls even on error."""
        self.install()
        try:
            yield self
        finally:
            self.uninstall()

    @property
    def is_installed(self) -> bool:
        return self._installed

    # -- kinematics --------------------------------------------------------
    def kinematics(self, data: mujoco.MjData | None = None) -> WheelKinematics:
        """The wheel's kinematics and normal load from data (positions and velocities
        must be current, e.g. after mj_forward or inside the passive callback)."""
        m, d = self.model, data if data is not None else self.data
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, self.body_id, self._vel6, 0)
        w, v = self._vel6[:3], self._vel6[3:]
        centre = d.xpos[self.body_id]
        axis = d.xaxis[self.joint_id]
        h = np.cross(axis, _Z)
        nh = float(np.linalg.norm(h))
        if nh < 1e-9:
            raise TireError(f"wheel {self.body!r} spin axis is vertical at t = {d.time:.6f} s")
        h = h / nh
        left = np.cross(_Z, h)
        camber = math.asin(max(-1.0, min(1.0, float(axis @ _Z))))
        height = float(centre[2]) - self.road_height_m
        comp = self._r0 - height
        rate = -float(v[2])
        fn = max(0.0, self._k * comp + self._c * rate) if comp > 0 else 0.0
        return WheelKinematics(float(d.time), tuple(map(float, centre)), tuple(map(float, h)), tuple(map(float, left)),
                               tuple(map(float, axis)), float(v @ h), float(v @ left), float(v[2]), float(w @ axis),
                               camber, height, comp, rate, fn)

    # -- the callback ------------------------------------------------------
    def _on_passive(self, m, d) -> None:
        t = float(d.time)
        if self._t_seen is None or t != self._t_seen:
            if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
                raise TireElementError("the RK4 integrator is not supported by the tire element; "
                                       "use Euler, implicit or implicitfast")
            if self._t_seen is not None and t < self._t_seen:
                self.tire.reset(t)
                self._spin_prev = None
            self._advance(m, d, t)
        force, torque, point = self._wrench
        mujoco.mj_applyFT(m, d, force, torque, point, self.body_id, d.qfrc_passive)

    def _advance(self, m, d, t: float) -> None:
        kin = self.kinematics(d)
        tire = self.tire
        tire.synchronize(t, WheelState(kin.v_x_mps, kin.v_y_mps, kin.omega_radps, kin.normal_load_N))
        spin = None
        if kin.normal_load_N > 0.0:
            inertia = float(d.M[self._m_diag])
            other = 0.0
            prev = self._spin_prev
            if prev is not None and t > prev[0]:
                other = inertia * (kin.omega_radps - prev[1]) / (t - prev[0]) - prev[2]
            spin = SpinCoupling(inertia, other)
        f = tire.advance(m.opt.timestep, spin)
        if kin.normal_load_N <= 0.0:
            f = TireForce()
        self._spin_prev = (t, kin.omega_radps, -tire.rolling_radius_m * float(f.fx_N))
        h, left = np.asarray(kin.heading), np.asarray(kin.left)
        force = float(f.fx_N) * h + float(f.fy_N) * left + float(f.fz_N) * _Z
        torque = float(f.mz_Nm) * _Z
        point = np.asarray(kin.centre_m) - tire.rolling_radius_m * _Z
        self._wrench = (force, torque, point)
        self._t_seen = t
        self.advances += 1
        self.last = ElementState(t, kin, tire.slip, f, tuple(map(float, force)), tuple(map(float, torque)),
                                 tuple(map(float, point)))

    # -- state -------------------------------------------------------------
    def reset(self) -> None:
        """Forget the time seen and reset the tire (next callback advances from d.time)."""
        self.tire.reset(float(self.data.time))
        self._t_seen = None
        self._spin_prev = None
        self._wrench = (np.zeros(3), np.zeros(3), np.zeros(3))
        self.last = None

    def get_state(self) -> dict:
        """Tire state plus the element's cache (for rewinding with set_state)."""
        return {"tire": self.tire.get_state(), "t_seen": self._t_seen,
                "wrench": tuple(a.copy() for a in self._wrench), "last": self.last, "advances": self.advances,
                "spin_prev": self._spin_prev}

    def set_state(self, state: dict) -> None:
        self.tire.set_state(state["tire"])
        self._t_seen = state["t_seen"]
        self._wrench = tuple(a.copy() for a in state["wrench"])
        self.last, self.advances, self._spin_prev = state["last"], state["advances"], state["spin_prev"]

    restore = set_state

    def __repr__(self) -> str:
        return f"TireElement(body={self.body!r}, hinge={self.hinge!r}, installed={self._installed})"
