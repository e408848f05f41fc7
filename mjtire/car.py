"""Tires on a whole car: `mjtire.attach(model, data)` and the `Tires` set.

    import mujoco, mjtire
    model = mujoco.MjModel.from_xml_path("models/sedan/scene.xml")
    data = mujoco.MjData(model)
    tires = mjtire.attach(model, data, params="205/55 R16")   # every body named *wheel*
    with tires.installed():
        tires.set_brake(800.0)                 # N m on every wheel, or {"front_left_wheel": 800.0, ...}
        mujoco.mj_step(model, data)
    tires["front_left_wheel"].last.force      # or tires.readings()

`attach` finds the wheel bodies (`wheels`: None = every body whose name
contains "wheel" and that has a spin hinge; a glob pattern; a list of body
names, patterns or `Wheel`s; or {body: params}), their spin hinges (a
body's only hinge, or its only horizontal one beside a steer hinge), builds
one `Tire` per wheel (`params`: a TireParams, a preset name or a size such
as "205/55 R16" for all, {body: ...} per wheel, or "from_geometry": each
wheel's tire sized from its cylinder), and makes one `TireElement` per
wheel, all on the same MjData.  `install()`/`uninstall()`/`installed()` put
them and the brakes in and out together.

Brakes and drive act through the model's actuators on each spin hinge, as
on a real car: the brake is an mjtire brake actuator (`mjtire.brakes`,
ctrl = brake torque command, holds a wheel at rest, never drives it), the
drive a motor.  `set_brake` and `set_drive` write their `data.ctrl`; ABS
controllers or a dm_control task may write the same controls directly.

Per step each tire's force, moment, slip, load and contact point are in
`tires[name].last` and `tires[name].fields` (`TIRE_FIELDS`), optionally
copied into `data.userdata` (`userdata=True`: tire k at 16 k, in the order
of `tires.names`) and into a user sensor on the wheel body (`<user
objtype="body" objname="<wheel>" dim="16" needstage="vel"/>`), so that
MuJoCo-side code can read them without mjtire objects.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from ._hooks import Installable
from .brakes import BRAKE_XML, Brake, find_brake, find_motor
from .mujoco_element import TIRE_FIELDS, TireElement, TireElementError, find_spin_hinge, wheel_geometry_radius
from .parallel import KernelPool
from .params import PRESETS, ParameterError, TireParams, tire_from_size
from .tire import Slip, Tire, TireForce

__all__ = ["TIRE_FIELDS", "TireReading", "Tires", "Wheel", "attach"]


@dataclass(frozen=True)
class Wheel:
    """An explicit wheel: body name, spin hinge (None: found on the body),
    tire parameters (None: attach's `params`), and the name it goes by in
    the set (None: the body's name)."""

    body: str
    hinge: str | None = None
    params: TireParams | str | None = None
    name: str | None = None


@dataclass(frozen=True)
class TireReading:
    """One tire's outputs after the last step (world frame unless said, SI).

    force_world_N, torque_world_Nm: the wrench applied to the wheel at
    point_world_m; contact_m: the contact point on the road; force: the
    wheel-frame TireForce (fz_N = the load); slip: slip ratio and angle;
    brake_torque_Nm: the torque the wheel's brake applied (> 0 opposing forward spin).
    """

    t_s: float
    force_world_N: tuple[float, float, float]
    torque_world_Nm: tuple[float, float, float]
    point_world_m: tuple[float, float, float]
    contact_m: tuple[float, float, float]
    force: TireForce
    slip: Slip
    in_contact: bool
    brake_torque_Nm: float

    @property
    def normal_load_N(self) -> float:
        return self.force.fz_N


def _resolve_params(value, body: str, model, body_id: int, joint_id: int) -> TireParams:
    if value is None:
        return TireParams()
    if isinstance(value, TireParams):
        return value
    if value == "from_geometry":
        r, width = wheel_geometry_radius(model, body_id, joint_id)[0], _cylinder_width(model, body_id)
        if r is None:
            raise TireElementError(f"params='from_geometry': wheel {body!r} has no cylinder, ellipsoid, sphere or mesh geom")
        return tire_from_size(radius_m=r, width_m=width if width is not None else 0.65 * r)
    if isinstance(value, str):
        if value in PRESETS:
            return PRESETS[value]()
        try:
            return tire_from_size(value)
        except ParameterError as exc:
            raise ParameterError(f"params[{body}]", f"{value!r} is neither a preset ({', '.join(PRESETS)}) nor a tire "
                                                    f"size: {exc.problem}") from None
    raise TireElementError(f"params for wheel {body!r}: expected TireParams, a preset, a size or 'from_geometry', "
                           f"got {type(value).__name__}")


def _cylinder_width(model, body_id: int) -> float | None:
    widths = [2.0 * float(model.geom_size[g, 1]) for g in range(model.ngeom)
              if model.geom_bodyid[g] == body_id and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER]
    return max(widths) if widths else None


def _body_names(model) -> list[str]:
    return [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, i) or "" for i in range(1, model.nbody)]


def _find_wheels(model, wheels) -> list[Wheel]:
    """Expand `wheels` into explicit Wheel entries (module docstring)."""
    names = _body_names(model)

    def by_pattern(pat: str, explicit: bool) -> list[Wheel]:
        if any(ch in pat for ch in "*?["):
            hits = [n for n in names if fnmatch.fnmatchcase(n.lower(), pat.lower())]
            hits = [n for n in hits if find_spin_hinge(model, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n)) >= 0]
            if not hits and explicit:
                raise TireElementError(f"no body with a spin hinge matches {pat!r} (bodies: {', '.join(names)})")
            return [Wheel(n) for n in hits]
        if pat not in names:
            raise TireElementError(f"model has no body named {pat!r} (bodies: {', '.join(names)})")
        return [Wheel(pat)]

    if wheels is None:
        out = by_pattern("*wheel*", False)
        if not out:
            raise TireElementError(f"no body named *wheel* with a spin hinge; name the wheels with wheels= "
                                   f"(bodies: {', '.join(names)})")
        return out
    if isinstance(wheels, str):
        return by_pattern(wheels, True)
    if isinstance(wheels, Mapping):
        return [Wheel(k, params=v) for k, v in wheels.items()]
    out: list[Wheel] = []
    for w in wheels:
        out.extend([w] if isinstance(w, Wheel) else by_pattern(w, True))
    return out


def attach(model: mujoco.MjModel, data: mujoco.MjData, wheels=None, params=None, *, exclude_groups=(),
           surfaces=None, surface_user_index: int | None = None, native_contact: str = "refuse",
           check_radius: bool = True, userdata: bool = False, userdata_offset: int = 0, threads: int = 1) -> Tires:
    """Tires on the wheels of a car (module docstring); not installed yet.

    params: TireParams, a preset name, a size ("205/55 R16"), "from_geometry",
    or {wheel name: one of those}; None: the default passenger tire.
    surfaces, surface_user_index, exclude_groups, native_contact,
    check_radius: passed to every TireElement.  userdata: copy each tire's
    TIRE_FIELDS to data.userdata[userdata_offset + 16 k : ...].  threads > 1:
    the tires advance together on that many threads while installed
    (bit-identical to one by one; each tire's compiled step releases the GIL).
    """
    if not (isinstance(threads, int) and threads >= 1):
        raise TireElementError(f"threads must be an integer >= 1, got {threads!r}")
    specs = _find_wheels(model, wheels)
    seen: set[str] = set()
    elements: dict[str, TireElement] = {}
    templates: dict[TireParams, Tire] = {}
    n_fields = len(TIRE_FIELDS)
    for k, w in enumerate(specs):
        name = w.name or w.body
        if name in seen:
            raise TireElementError(f"wheel {name!r} is given twice")
        seen.add(name)
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, w.body)
        if bid < 0:
            raise TireElementError(f"model has no body named {w.body!r}")
        jid = find_spin_hinge(model, bid) if w.hinge is None else mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, w.hinge)
        p = w.params if w.params is not None else (params.get(name, params.get(w.body)) if isinstance(params, Mapping)
                                                   else params)
        if isinstance(params, Mapping) and w.params is None and name not in params and w.body not in params:
            raise TireElementError(f"params has no entry for wheel {name!r} (entries: {', '.join(params)})")
        tp = _resolve_params(p, w.body, model, bid, max(jid, 0))
        if tp not in templates:  # one build per distinct tire; the others copy it
            templates[tp] = Tire(tp)
        tire = templates[tp].copy()
        tire.reset()
        adr = userdata_offset + n_fields * k if userdata else None
        elements[name] = TireElement(model, data, tire, body=w.body, hinge=w.hinge, native_contact=native_contact,
                                     exclude_groups=exclude_groups, check_radius=check_radius, surfaces=surfaces,
                                     surface_user_index=surface_user_index, userdata_adr=adr)
    return Tires(model, data, elements, threads)


class Tires(Installable):
    """A set of TireElements on one MjData, with their brakes and drive motors.

    Index by wheel name (`tires["front_left_wheel"]` is the TireElement);
    `names` keeps the order (and the userdata order).  `brakes[name]` is the
    wheel's `Brake` (None if its hinge has no brake actuator), `motors[name]`
    the drive motor's actuator id (-1: none).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, elements: dict[str, TireElement], threads: int = 1):
        self.model, self.data = model, data
        self.threads = threads
        self._pool = None
        self.elements = dict(elements)
        self.names = list(self.elements)
        self.brakes: dict[str, Brake | None] = {}
        self.motors: dict[str, int] = {}
        for name, el in self.elements.items():
            a = find_brake(model, el.joint_id)
            self.brakes[name] = Brake(model, data, a) if a >= 0 else None
            self.motors[name] = find_motor(model, el.joint_id)
        self._installed = False

    # -- the set -------------------------------------------------------------
    def __getitem__(self, name: str) -> TireElement:
        try:
            return self.elements[name]
        except KeyError:
            raise KeyError(f"no wheel {name!r} (wheels: {', '.join(self.names)})") from None

    def __iter__(self):
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def items(self):
        return self.elements.items()

    # -- installation ----------------------------------------------------------
    def install(self) -> Tires:
        """Install every element and brake (after compiling models: MuJoCo's rule)."""
        if self._installed:
            return self
        done = []
        try:
            for name in self.names:
                self.elements[name].install()
                done.append(self.elements[name])
                if self.brakes[name] is not None:
                    self.brakes[name].install()
                    done.append(self.brakes[name])
        except Exception:
            for obj in reversed(done):
                obj.uninstall()
            raise
        if self.threads > 1 and len(self.names) > 1:
            self._pool = KernelPool(self.threads)  # the stepping thread and threads - 1 workers
            for el in self.elements.values():
                el.executor = self._pool
        self._installed = True
        return self

    def uninstall(self) -> None:
        for name in reversed(self.names):
            if self.brakes[name] is not None:
                self.brakes[name].uninstall()
            self.elements[name].uninstall()
            self.elements[name].executor = None
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
        self._installed = False

    def reset(self) -> None:
        """Reset every tire and brake (undeformed, at data.time)."""
        for name in self.names:
            self.elements[name].reset()
            if self.brakes[name] is not None:
                self.brakes[name].reset()

    # -- commands ------------------------------------------------------------
    def _per_wheel(self, value, what: str) -> dict[str, float]:
        if isinstance(value, Mapping):
            for k in value:
                if k not in self.elements:
                    raise TireElementError(f"{what}: no wheel {k!r} (wheels: {', '.join(self.names)})")
            return {k: float(v) for k, v in value.items()}
        return {k: float(value) for k in self.names}

    def set_brake(self, torque_Nm) -> None:
        """Brake torque command (N m, >= 0) for every wheel, or {wheel: torque}."""
        for name, T in self._per_wheel(torque_Nm, "set_brake").items():
            b = self.brakes[name]
            if b is None:
                el = self.elements[name]
                raise TireElementError(f"wheel {name!r} has no brake actuator on hinge {el.hinge!r}; add "
                                       f"<general joint=\"{el.hinge}\" {BRAKE_XML}/> to the model's <actuator>")
            if T < 0:
                raise TireElementError(f"set_brake: the brake torque for {name!r} must be >= 0, got {T:g}")
            self.data.ctrl[b.actuator_id] = T

    def set_drive(self, torque_Nm) -> None:
        """Drive torque (N m, > 0 forward) on every wheel, or {wheel: torque}, through its motor."""
        for name, T in self._per_wheel(torque_Nm, "set_drive").items():
            a = self.motors[name]
            if a < 0:
                el = self.elements[name]
                raise TireElementError(f"wheel {name!r} has no motor on hinge {el.hinge!r}; add "
                                       f"<motor joint=\"{el.hinge}\"/> to the model's <actuator>")
            self.data.ctrl[a] = T / float(self.model.actuator_gear[a, 0])

    def match_spin(self) -> None:
        """Set every wheel's spin to free rolling at its current speed over the
        road (after setting the car's velocity; calls mj_forward)."""
        m, d = self.model, self.data
        mujoco.mj_forward(m, d)
        for el in self.elements.values():
            kin = el.kinematics(d)
            d.qvel[int(m.jnt_dofadr[el.joint_id])] += kin.v_x_mps / el.tire.rolling_radius_m - kin.omega_radps
        mujoco.mj_forward(m, d)

    # -- outputs -------------------------------------------------------------
    def reading(self, name: str) -> TireReading | None:
        """The wheel's outputs after the last step (None before the first)."""
        el = self[name]
        last = el.last
        if last is None:
            return None
        b = self.brakes[name]
        return TireReading(last.t_s, last.force_world_N, last.torque_world_Nm, last.point_world_m,
                           last.kinematics.contact_m, last.force, last.slip, last.force.fz_N > 0,
                           b.torque_Nm if b is not None else 0.0)

    def readings(self) -> dict[str, TireReading | None]:
        return {n: self.reading(n) for n in self.names}

    def fields(self) -> np.ndarray:
        """(n_wheels, len(TIRE_FIELDS)) array of every tire's fields, in `names` order."""
        return np.stack([self.elements[n].fields for n in self.names])

    def __repr__(self) -> str:
        return f"Tires({', '.join(self.names)}; installed={self._installed})"
