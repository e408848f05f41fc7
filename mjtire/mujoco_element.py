"""A `Tire` as a MuJoCo force element.

`TireElement(model, data, tire, body="wheel")` attaches a Persson lattice
tire to a wheel body of any MjModel.  Each new simulated time it

1. reads the wheel's pose and velocity (`mj_objectVelocity`, mjOBJ_XBODY:
   world orientation, at the body origin = the wheel centre),
2. finds the road under the wheel in the scene (`mjtire.road.SceneRoad`: a
   ray cast along the wheel's down direction against the scene's geoms:
   plane, box, heightfield, mesh, ...; the wheel's own kinematic tree and
   the geom groups in `exclude_groups` are never road; a single plane is
   computed analytically): the contact point on the road, the local road
   normal n and the tire's compression.  No road within the tire's radius,
   or a wheel over the edge of a geom: airborne (no force, not an error),
3. derives the wheel frame in that local road frame: spin axis a = the hinge
   axis in the world; heading h = a x n normalised (the wheel's forward
   direction in the road's tangent plane; a hinge axis pointing left gives h
   forward); left l = n x h; camber = asin(a . n) (> 0 with the wheel's top
   leaning away from the axis; the tire's `WheelState.camber_rad` is its
   negative, > 0 leaning towards l, and shifts the footprint's load there),
4. computes the velocities relative to the road (a moving road body's
   velocity at the contact point is subtracted): v_x = v . h, v_y = v . l,
   Omega = w . a (the spin over the road), and the normal force of a radial
   spring and damper on the compression (the depth of the wheel disc of the
   tire's unloaded radius R0 below the road's tangent plane; R0 - height at
   zero camber): F_N = max(0, k comp + c comp_rate), comp_rate = -v . n,
   while comp > 0, else 0 (k, c from `TireParams.radial_*`),
5. switches the friction of the tread on other surfaces (`surfaces`: per
   geom, see `mjtire.surfaces`), does what `tire.synchronize(t, WheelState(...))`
   and `tire.advance(model.opt.timestep, SpinCoupling(I, T))` do, in one
   compiled call with step 6's wrench (`mjtire.element_step`): the force is
   the tire's mean over the coming step [t, t + dt].  The tire integrates the
   wheel's spin with its own reaction in its body steps (I the hinge's
   diagonal of MuJoCo's mass matrix, T every other torque on the spin,
   taken from how MuJoCo's spin changed over the previous step beyond the
   tire's torque).  MuJoCo then integrates the spin with the mean of that
   same torque and lands where the tire did, so the stiff rim-belt loop is
   closed inside the tire: without it the one-step lag of an explicit force
   rings at 1.5-2 ms steps.
6. adds the wrench to `d.qfrc_passive` with `mj_applyFT` inside the passive
   callback: F = Fx h + Fy l + Fz n and torque Mz n (world frame, true
   signs), applied at the point c - R_e w, c the wheel centre, w the unit
   vector in the wheel plane closest to n (the direction from the contact to
   the centre) and R_e the tire's rolling radius.  That point, not the road
   surface, is where the rim's velocity equals the lattice's slip velocity
   (its velocity along h is v_x - Omega R_e), so the power the wrench takes
   from the rim equals the power the lattice absorbs (energy-consistent); it
   lies below the road by the tire's compression (about 1-2 cm), which only
   shifts the lever arm of Fz, zero at zero camber.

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
- The tire's radius is checked against the wheel's own geometry (the largest
  cylinder, ellipsoid, sphere or mesh on the wheel body, measured from the
  spin axis): more than 5 % apart is refused with both numbers, unless
  `check_radius=False`.  A body without such a geom is not checked.
- A copied MjData (`copy.copy(d)`) is not registered: it gets no tire force
  unless an element is created for it.

`element.last` is an `ElementState` (frozen): time, kinematics, slip, the
wheel-frame `TireForce` and the world wrench applied, for logging; it is
built when first asked for after a step (6 us), and `element.force`,
`element.slip` and `element.fields` give parts of it without building it.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ._hooks import Hook, Installable
from ._jit import entry_point, shared_entry
from ._records import record
from .element_step import E_CODE, ELEMENT_OK, ELEMENT_SIZE, W_FORCE, W_POINT, W_TORQUE, element_call
from .parallel import run_calls
from .road import RoadContact, SceneRoad, point_velocity
from .tire import Slip, Tire, TireError, TireForce, WheelState
from .wheel_frame import (
    FRAME_AXIS_ALONG_NORMAL,
    FRAME_OK,
    KIN_CAMBER,
    KIN_LOAD,
    KIN_OMEGA,
    KIN_SIZE,
    KIN_SPIN,
    KIN_VX,
    KIN_VY,
    wheel_frame,
    wheel_over_plane,
)

# An int for the per-step check: comparing with a MuJoCo enum member costs 2.5 us, an int 0.4 us.
_RK4 = int(mujoco.mjtIntegrator.mjINT_RK4)
_XBODY = int(mujoco.mjtObj.mjOBJ_XBODY)
RADIUS_TOLERANCE = 0.05  # tire and wheel geometry radii further apart than this are refused


MAX_TIMESTEP_S = 2e-3
"""The longest MuJoCo step the coupling is verified at (tests/test_coupling.py)."""


class TireElementError(ValueError):
    """The model or its options cannot carry the tire (the message says what to change)."""


@record
class WheelKinematics:
    """What the element read from MuJoCo at time t_s (world frame unless said).

    centre_m: wheel centre; heading, left, axis: unit vectors; v_x_mps, v_y_mps:
    centre velocity along heading and left; v_z_mps: vertical; omega_radps:
    spin about the axis over the road; camber_rad; height_m: centre height over
    the road's tangent plane (along its normal); compression_m,
    compression_rate_mps; normal_load_N; normal: the local road normal;
    contact_m: the contact point on the road; road_geom: the road geom's id
    (-1 airborne); spin_radps: the wheel's angular velocity about the road
    normal (yaw rate plus the camber's share of the spin; the tire's turn
    slip).  Velocities are relative to the road's body.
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
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    contact_m: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    road_geom: int = -1
    spin_radps: float = 0.0

    @property
    def in_contact(self) -> bool:
        return self.road_geom >= 0 or (self.compression_m > 0 and self.normal_load_N > 0)

    @property
    def v_c_mps(self) -> float:
        return math.hypot(self.v_x_mps, self.v_y_mps)

    @property
    def slip_angle_rad(self) -> float:
        """theta = atan2(v_y, |v_x|) (0 below 1 mm/s; as `mjtire.tire.Slip`)."""
        return math.atan2(self.v_y_mps, abs(self.v_x_mps)) if self.v_c_mps > 1e-3 else 0.0


@record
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

def _passive_factory(hook: Hook):
    def _dispatch(m, d):
        if hook.previous is not None:
            hook.previous(m, d)
        els = hook.registry.get(d, ())
        if len(els) > 1:
            pool = next((el.executor for el in els if el.executor is not None), None)
            if pool is not None:
                _advance_together(els, m, d, pool)
        for el in els:
            el._on_passive(m, d)
    return _dispatch


def _advance_together(elements, m, d, pool) -> None:
    """Advance the elements of one MjData that are due, their compiled steps
    (`element_step.element_call`: the tire's call and kernel, the wrench)
    concurrently on `pool` (a `mjtire.parallel.KernelPool` or an executor: the
    calling thread and the workers take them in turn; they release the GIL);
    the kinematics before and the checks after stay serial.  The elements
    share nothing, so the result is bit-identical to advancing them one by one."""
    t = float(d.time)
    begun = [el for el in elements if el._due(m, t)]
    calls = [el._begin(m, d, t) for el in begun]
    run_calls(shared_entry([el._step_entry for el in begun], element_call), calls, pool)
    for el in begun:
        el._finish(d, t)


def _sensor_factory(hook: Hook):
    def _dispatch(m, d, stage):
        if hook.previous is not None:
            hook.previous(m, d, stage)
        for el in hook.registry.get(d, ()):
            el._on_sensor(m, d, stage)
    return _dispatch


_PASSIVE = Hook("passive", _passive_factory)
_SENSOR = Hook("sensor", _sensor_factory)

TIRE_FIELDS = ("force_x_N", "force_y_N", "force_z_N", "torque_x_Nm", "torque_y_Nm", "torque_z_Nm",
               "contact_x_m", "contact_y_m", "contact_z_m", "fx_N", "fy_N", "fz_N", "mz_Nm",
               "slip_ratio", "slip_angle_rad", "in_contact")
"""What `TireElement.fields` holds (and the userdata / user sensor copies): the
world wrench applied to the wheel (force and torque, N and N m, applied at
`ElementState.point_world_m`), the road contact point (m; 0 when airborne),
the wheel-frame force and moment (`TireForce`: Fx, Fy, Fz = load, Mz), slip
ratio, slip angle (rad) and 1.0 in contact / 0.0 airborne."""


_FIELD_FZ = TIRE_FIELDS.index("fz_N")


def installed_elements(data: mujoco.MjData) -> list[TireElement]:
    """The elements currently installed on this MjData."""
    return _PASSIVE.objects(data)


class TireElement(Installable):
    """A Tire on a wheel body of an MjModel (see the module docstring).

    body: the wheel body's name; its origin must be the wheel centre.
    hinge: the spin hinge's name (default: the body's only hinge joint, or its
    only hinge with a horizontal axis when the body also steers).
    road_height_m: None (default) finds the road in the scene; a number
    makes the road the fixed plane z = road_height_m instead.
    exclude_groups: geom groups (0-5) that are never road.
    native_contact: "refuse" (default) or "disable" for wheel geoms that collide.
    check_radius: refuse a tire whose radius differs from the wheel geometry's by > 5 %.
    surfaces: {geom name: `mjtire.surfaces.Surface`} friction per road geom;
    surface_user_index: read a friction scale from geom user data at this index
    (see `mjtire.surfaces`).
    userdata_adr: copy `fields` (TIRE_FIELDS) to data.userdata[adr:adr + 16] each step.
    sensor: a user sensor's name to fill with `fields` (its first dim values;
    needstage "vel" or "acc" sees the current step, "pos" the previous one);
    "auto" (default) takes the user sensor whose objtype is body and objname
    this wheel body, if the model has one; None fills none.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, tire: Tire, body: str = "wheel",
                 hinge: str | None = None, road_height_m: float | None = None, native_contact: str = "refuse",
                 exclude_groups=(), check_radius: bool = True, surfaces=None, surface_user_index: int | None = None,
                 userdata_adr: int | None = None, sensor: str | None = "auto"):
        self.model, self.data, self.tire = model, data, tire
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
        self.wheel_radius_m, self.wheel_geom = wheel_geometry_radius(model, bid, self.joint_id)
        if check_radius:
            self._check_radius()
        try:
            self.road = SceneRoad(model, bid, self._r0, exclude_groups, plane_height_m=road_height_m)
        except ValueError as exc:
            raise TireElementError(f"exclude_groups: {exc}") from None
        from .surfaces import SurfaceLookup

        self.surfaces = SurfaceLookup(model, tire, surfaces, surface_user_index, self.road)
        self._contact: RoadContact | None = None
        self._touching: bool | None = None  # at the last kinematics: on the road (None: none yet)
        self._road_geom = -1
        self.executor = None
        """A `mjtire.parallel.KernelPool` (or a concurrent.futures executor of threads) on
        which this MjData's tires advance together (`mjtire.attach(..., threads=N)` sets
        it); None: one after the other."""
        self._t_seen: float | None = None
        self._step_entry, self._entry_groups = None, None  # `_begin`'s
        self._wrench9 = np.zeros(9)  # force, torque, point (`element_step`)
        self._wrench = (self._wrench9[W_FORCE:W_FORCE + 3], self._wrench9[W_TORQUE:W_TORQUE + 3],
                        self._wrench9[W_POINT:W_POINT + 3])
        self._elem = np.zeros(ELEMENT_SIZE)  # the last advance's time, spin and tire torque (`element_step`)
        dof = int(model.jnt_dofadr[self.joint_id])
        self._m_diag = int(model.M_rowadr[dof] + model.M_rownnz[dof] - 1)  # the hinge's diagonal in data.M (CSR, lower)
        # What the callback (always on self.model and self.data) reads each step, kept: an attribute
        # of MjModel or MjData costs 0.1-0.4 us per access.
        self._opt, self._M, self._qfrc_passive = model.opt, data.M, data.qfrc_passive
        self._centre, self._axis = data.xpos[bid], data.xaxis[self.joint_id]  # the wheel's, as views
        # `last`, `force` and `slip` once built for the last step (None: not yet asked for).
        self._last: ElementState | None = None
        self._force: TireForce | None = None
        self._slip: Slip | None = None
        self.advances = 0
        self._installed = False
        self._vel6 = np.zeros(6)
        self._vel6_road = np.zeros(6)  # over a moving road
        self._road6 = np.zeros(6)
        self._hit = np.zeros(5)  # the plane's contact (`plane_contact`)
        self._kin = np.zeros(KIN_SIZE)  # `kinematics`'
        self._kin_step = np.zeros(KIN_SIZE)  # the last advance's
        self._step_geom = -1  # the road geom under it
        self.fields = np.zeros(len(TIRE_FIELDS))
        self.userdata_adr = self._check_userdata(userdata_adr)
        self.sensor_id = self._find_sensor(sensor)
        i = self.sensor_id  # its stage and slots, taken once: three MjModel reads cost 1 us a callback
        self._sensor = ((int(model.sensor_needstage[i]), int(model.sensor_adr[i]),
                         min(int(model.sensor_dim[i]), len(self.fields))) if i >= 0 else None)
        self._sensordata = data.sensordata

    @property
    def contact(self) -> RoadContact | None:
        """The road under the wheel at the last kinematics (None before the first);
        on a plane it is built when asked for."""
        if self._contact is None and self._touching is not None:
            self._contact = self.road.contact_on_plane(self._hit) if self._touching else self.road._airborne()
        return self._contact

    @property
    def road_height_m(self) -> float | None:
        return self.road.plane_height_m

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
        j = find_spin_hinge(m, self.body_id)
        if j < 0:
            hinges = [j for j in range(m.njnt)
                      if m.jnt_bodyid[j] == self.body_id and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
            names = ", ".join(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"#{j}" for j in hinges)
            raise TireElementError(f"body {self.body!r} has {len(hinges)} hinge joints ({names or 'none'}) and no single "
                                   f"one with a horizontal axis; name the spin hinge with hinge=")
        return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j), j

    def _check_userdata(self, adr):
        if adr is None:
            return None
        n = len(TIRE_FIELDS)
        if not (isinstance(adr, int) and adr >= 0 and adr + n <= self.model.nuserdata):
            raise TireElementError(f"userdata_adr = {adr!r}: the tire writes {n} values there but the model has "
                                   f"nuserdata = {self.model.nuserdata}; add <size nuserdata=\"{(adr or 0) + n}\"/> "
                                   f"(or more) to the MJCF")
        return adr

    def _find_sensor(self, sensor) -> int:
        m = self.model
        if sensor is None:
            return -1
        if sensor == "auto":
            for i in range(m.nsensor):
                if (m.sensor_type[i] == mujoco.mjtSensor.mjSENS_USER and m.sensor_objtype[i] == mujoco.mjtObj.mjOBJ_BODY
                        and m.sensor_objid[i] == self.body_id):
                    return i
            return -1
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, sensor)
        if i < 0 or m.sensor_type[i] != mujoco.mjtSensor.mjSENS_USER:
            raise TireElementError(f"sensor {sensor!r}: the model has no user sensor of that name")
        return i

    def _on_sensor(self, m, d, stage) -> None:
        if self._sensor is not None and self._sensor[0] == stage:
            _, adr, dim = self._sensor
            (self._sensordata if d is self.data else d.sensordata)[adr:adr + dim] = self.fields[:dim]

    def _check_radius(self) -> None:
        rw, rt = self.wheel_radius_m, self._r0
        if rw is None or abs(rt - rw) <= RADIUS_TOLERANCE * rw:
            return
        raise TireElementError(
            f"tire radius {rt:.4f} m and wheel {self.body!r} radius {rw:.4f} m (geom {self.wheel_geom}) differ by "
            f"{100 * abs(rt - rw) / rw:.0f} % (more than {100 * RADIUS_TOLERANCE:.0f} %); build the tire for this "
            f"wheel (TireParams.from_size(radius_m={rw:.4g}, width_m=...)) or pass check_radius=False")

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
        """Register on self.data and make sure the dispatcher is the passive callback
        (and the sensor callback, when the element fills a user sensor)."""
        if self._installed:
            return self
        self._check_options()
        _PASSIVE.register(self.data, self)
        if self.sensor_id >= 0:
            _SENSOR.register(self.data, self)
        self._installed = True
        return self

    def uninstall(self) -> None:
        if not self._installed:
            return
        _PASSIVE.unregister(self.data, self)
        if self.sensor_id >= 0:
            _SENSOR.unregister(self.data, self)
        self._installed = False

    # -- kinematics --------------------------------------------------------
    def kinematics(self, data: mujoco.MjData | None = None) -> WheelKinematics:
        """The wheel's kinematics and normal load from data (positions and velocities
        must be current, e.g. after mj_forward or inside the passive callback)."""
        d = data if data is not None else self.data
        return _kinematics_of(self._frame(d, self._kin), float(d.time), self._road_geom)

    def normal_load_N(self, data: mujoco.MjData | None = None) -> float:
        """`kinematics(data).normal_load_N` alone (settling a car)."""
        return float(self._frame(data if data is not None else self.data, self._kin)[KIN_LOAD])

    def _frame(self, d: mujoco.MjData, out: np.ndarray) -> np.ndarray:
        """The kinematics into `out` as `mjtire.wheel_frame` lays them out (KIN_*), compiled;
        the road under the wheel is kept as `self.contact`.  TireError for a spin axis along
        the road's normal."""
        m, road = self.model, self.road
        mujoco.mj_objectVelocity(m, d, _XBODY, self.body_id, self._vel6, 0)
        if d is self.data:
            centre, axis = self._centre, self._axis
        else:
            centre, axis = d.xpos[self.body_id], d.xaxis[self.joint_id]
        if road.mode == "rays":
            try:
                contact = road.query(d, centre, axis)
            except ValueError:  # the spin axis along the road's normal
                answer = FRAME_AXIS_ALONG_NORMAL
            else:
                answer = self._frame_over(contact, m, d, centre, axis, out)
        else:
            answer = wheel_over_plane(centre, axis, self._vel6, *road.plane_of(d), self._r0, self._k, self._c,
                                      road._up, self._hit, out)
            self._contact, self._touching = None, answer == FRAME_OK  # `contact` builds it when asked
            self._road_geom = road.plane_geom if self._touching else -1
        if answer == FRAME_AXIS_ALONG_NORMAL:
            raise TireError(f"wheel {self.body!r} spin axis is along the road normal at t = {d.time:.6f} s")
        return out

    def _frame_over(self, contact: RoadContact, m, d, centre, axis, out) -> int:
        """`wheel_frame` over the rays' contact (the wheel's velocity over a moving road's)."""
        w6 = self._vel6
        if contact.in_contact and contact.body_id > 0:
            v_road, w_road = point_velocity(m, d, contact.body_id, contact.point_m, self._road6)
            w6 = self._vel6_road
            np.subtract(self._vel6[:3], w_road, out=w6[:3])
            np.subtract(self._vel6[3:], v_road, out=w6[3:])
        self._contact, self._touching, self._road_geom = contact, contact.in_contact, contact.geom_id
        return wheel_frame(centre, axis, w6, contact.normal, contact.point_m, contact.depth_m, contact.height_m,
                           contact.in_contact, self._k, self._c, out)

    # -- the callback ------------------------------------------------------
    def _on_passive(self, m, d) -> None:
        t = float(d.time)
        if self._due(m, t):
            args = self._begin(m, d, t)  # before `_step_entry`, which it may take anew
            self._step_entry(*args)
            self._finish(d, t)
        force, torque, point = self._wrench
        mujoco.mj_applyFT(m, d, force, torque, point, self.body_id, self._qfrc_passive)

    def _due(self, m, t: float) -> bool:
        """Whether time t is new (then the tire advances); resets it on a rewind."""
        if self._t_seen is not None and t == self._t_seen:
            return False
        if self._opt.integrator == _RK4:
            raise TireElementError("the RK4 integrator is not supported by the tire element; "
                                   "use Euler, implicit or implicitfast")
        if self._t_seen is not None and t < self._t_seen:
            self.tire.reset(t)
            self.road.reset()
            self._elem.fill(0.0)
        return True

    def _begin(self, m, d, t: float) -> tuple:
        """The kinematics, and `element_call`'s arguments for the step from t (with
        `_step_entry`, its compiled entry for them, taken anew when the tire rebinds)."""
        kin = self._frame(d, self._kin_step)
        self._step_geom = self._road_geom
        if self.surfaces.active:
            self.surfaces.update(d, self.contact, _kinematics_of(kin, t, self._road_geom))
        tire = self.tire
        groups = tire._kernel_groups or tire._bind_kernel_groups()
        args = (kin, self._elem, bool(self._touching), t, float(self._M[self._m_diag]), self._wrench9, self.fields,
                tire._call, tire._consts, self._opt.timestep, *groups, tire._out)
        if groups is not self._entry_groups:
            self._step_entry, self._entry_groups = entry_point(element_call, args), groups
        return args

    def _finish(self, d, t: float) -> None:
        """The step's checks (TireError where and when), and its fields to userdata."""
        if self._elem[E_CODE] != ELEMENT_OK:
            k = self._kin_step.tolist()
            wheel = WheelState(k[KIN_VX], k[KIN_VY], k[KIN_OMEGA], k[KIN_LOAD], k[KIN_SPIN], -k[KIN_CAMBER])
            raise TireError(f"non-finite wheel state at t = {t:.6f} s: {wheel}")
        self.tire._check_call(self._opt.timestep)
        self._t_seen = t
        self.advances += 1
        self._last = self._force = self._slip = None
        if self.userdata_adr is not None:
            d.userdata[self.userdata_adr:self.userdata_adr + len(self.fields)] = self.fields

    @property
    def force(self) -> TireForce | None:
        """`last.force` without building `last`: the last step's wheel-frame force
        (zero airborne; None before the first advance and after `reset`)."""
        if self._force is None and self._t_seen is not None:
            self._force = self.tire.force if self.fields[_FIELD_FZ] > 0.0 else TireForce()
        return self._force

    @property
    def slip(self) -> Slip | None:
        """`last.slip` without building `last` (None before the first advance and after `reset`)."""
        if self._slip is None and self._t_seen is not None:
            self._slip = self.tire.slip
        return self._slip

    @property
    def last(self) -> ElementState | None:
        """The last step's wrench and what it came from (None before the first advance
        and after `reset`); built when first asked for after each advance."""
        if self._last is None and self._t_seen is not None:
            kin = _kinematics_of(self._kin_step, self._t_seen, self._step_geom)
            w = self._wrench9.tolist()
            self._last = ElementState(self._t_seen, kin, self.slip, self.force, tuple(w[W_FORCE:W_FORCE + 3]),
                                      tuple(w[W_TORQUE:W_TORQUE + 3]), tuple(w[W_POINT:W_POINT + 3]))
        return self._last

    # -- state -------------------------------------------------------------
    def reset(self) -> None:
        """Forget the time seen and reset the tire (next callback advances from d.time)."""
        self.tire.reset(float(self.data.time))
        self.road.reset()
        self._t_seen = None
        self._elem.fill(0.0)
        self._wrench9.fill(0.0)
        self._last = self._force = self._slip = None
        self.fields.fill(0.0)

    def get_state(self) -> dict:
        """Tire state plus the element's cache (for rewinding with set_state)."""
        return {"tire": self.tire.get_state(), "t_seen": self._t_seen, "wrench": self._wrench9.copy(),
                "last": self.last, "advances": self.advances, "element": self._elem.copy(),
                "road_up": self.road._up.copy(), "fields": self.fields.copy()}

    def set_state(self, state: dict) -> None:
        self.tire.set_state(state["tire"])
        self._t_seen = state["t_seen"]
        self._wrench9[:] = state["wrench"]
        self._last, self.advances = state["last"], state["advances"]
        self._force, self._slip = None, None
        self._elem[:] = state["element"]
        self.road._up = state["road_up"].copy()
        self.fields[:] = state["fields"]

    restore = set_state

    def __repr__(self) -> str:
        return f"TireElement(body={self.body!r}, hinge={self.hinge!r}, installed={self._installed})"


def _kinematics_of(kin: np.ndarray, t: float, road_geom: int) -> WheelKinematics:
    """`WheelKinematics` from `mjtire.wheel_frame`'s KIN_* array."""
    v = kin.tolist()
    return WheelKinematics(t, (v[0], v[1], v[2]), (v[3], v[4], v[5]), (v[6], v[7], v[8]),
                           (v[9], v[10], v[11]), v[12], v[13], v[14], v[15], v[16], v[17], v[18], v[19], v[20],
                           (v[21], v[22], v[23]), (v[24], v[25], v[26]), road_geom, v[27])


# -- model inspection ---------------------------------------------------------

def find_spin_hinge(m: mujoco.MjModel, body_id: int) -> int:
    """The body's spin hinge: its only hinge, or its only hinge whose axis is
    horizontal (|a_z| < 0.5) at the model's reference configuration (a front
    wheel body that also has a steer hinge); -1 if neither exists."""
    hinges = [j for j in range(m.njnt) if m.jnt_bodyid[j] == body_id and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    if len(hinges) == 1:
        return hinges[0]
    if not hinges:
        return -1
    d0 = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d0)
    flat = [j for j in hinges if abs(float(d0.xaxis[j][2])) < 0.5]
    return flat[0] if len(flat) == 1 else -1


def wheel_geometry_radius(m: mujoco.MjModel, body_id: int, joint_id: int) -> tuple[float | None, str | None]:
    """(radius, geom name) of the wheel's geometry: the largest distance from the
    spin axis (the hinge line, body frame) of its cylinder, ellipsoid, sphere
    and mesh geoms; (None, None) if the body has none."""
    a = np.asarray(m.jnt_axis[joint_id], dtype=float)
    a = a / np.linalg.norm(a)
    origin = np.asarray(m.jnt_pos[joint_id], dtype=float)
    best, name = None, None
    G = mujoco.mjtGeom
    t = np.linspace(0.0, 2.0 * np.pi, 73)[:-1]
    for g in range(m.ngeom):
        if m.geom_bodyid[g] != body_id:
            continue
        typ, size = int(m.geom_type[g]), m.geom_size[g]
        if typ == G.mjGEOM_CYLINDER:
            ring = np.stack([size[0] * np.cos(t), size[0] * np.sin(t), np.zeros_like(t)], 1)
            pts = np.concatenate([ring + [0, 0, size[1]], ring - [0, 0, size[1]]])
        elif typ in (G.mjGEOM_ELLIPSOID, G.mjGEOM_SPHERE):
            sx, sy, sz = (size if typ == G.mjGEOM_ELLIPSOID else (size[0],) * 3)[:3]
            th, ph = np.meshgrid(t, np.linspace(0.0, np.pi, 37))
            pts = np.stack([sx * np.sin(ph) * np.cos(th), sy * np.sin(ph) * np.sin(th), sz * np.cos(ph)], -1).reshape(-1, 3)
        elif typ == G.mjGEOM_MESH:
            mid = int(m.geom_dataid[g])
            adr, num = int(m.mesh_vertadr[mid]), int(m.mesh_vertnum[mid])
            pts = np.asarray(m.mesh_vert[adr:adr + num], dtype=float)
        else:
            continue
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.geom_quat[g])
        body_pts = pts @ rot.reshape(3, 3).T + m.geom_pos[g] - origin
        radial = body_pts - np.outer(body_pts @ a, a)
        r = float(np.max(np.linalg.norm(radial, axis=1)))
        if best is None or r > best:
            best, name = r, mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"#{g}"
    return best, name
