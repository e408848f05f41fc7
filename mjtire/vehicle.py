"""Vehicle runs in MuJoCo: the `kind = "vehicle"` scenario and `mjtire run`.

    mjtire run scenarios/abs_known_slip.toml --out out/abs [--set abs.target_slip=0.08]

Scenario contract (tables; unknown keys are errors):

- `[model]` mjcf (path relative to the scenario file or to the repo's
  `models/`, default "quarter_car/scene.xml"), body ("wheel"), hinge (default:
  the body's only hinge), timestep_s (default: the model's; must be a
  multiple of the tire's body step).
- `[vehicle]` initial_speed_mps (27), pre_roll_s (0.1: free rolling with
  zero brake torque before t = 0, so that the tire is deformed and settled
  when braking starts at t = 0), output_dt_s (1e-3: timeseries interval).
- `[stop]` speed_mps (stop when v_c <= it; 0 means at rest, v_c < 0.01
  m/s) and/or time_s (simulated time limit after t = 0).  At least one.
- `[brake]` mode = "abs" | "torque" | "lock"; torque_Nm for "torque";
  lock_torque_Nm (20000) for "lock"; mechanism = "actuator" (default: the
  model's brake actuator on the hinge, `mjtire.brakes`) or "frictionloss"
  (the earlier runner's dry friction on the hinge, for comparison).
- `[abs]` algorithm = "known_slip" | "gradient" | "wheel_decel",
  torque_step_Nm (200), period_s (0.03), target_slip (0.05, known_slip; "auto":
  the tire's own s* at the wheel's static load and the initial speed, from a
  quick rig sweep, `mjtire.slip_target`; the summary gives it as abs_target_slip),
  initial_torque_Nm (0), sampling ("instant" or "mean": what a decision sees,
  see mjtire.abs), min_speed_mps (0: below this car speed the ABS
  stops deciding and the brake holds `hold_torque_Nm`, default its last
  torque; production ABS hands over near standstill), and for wheel_decel
  release_decel_mps2, hold_decel_mps2, release_steps, reapply_fraction.
- `[tire]`, `[footprint]`, `[friction]`: as in sweeps (`mjtire.scenario.tire_params`;
  `[tire] size = "225/45 R17"` builds the tire from its size).
- `[surfaces.<geom name>]`: the road geom's friction (`mjtire.surfaces.Surface`):
  friction_scale (1.0), compound or branches_csv (relative to the scenario
  file; default the tire's own), D_m.  E.g. `[surfaces.wet_patch]
  friction_scale = 0.5` on `quarter_car/scene_wet.xml`.  An unknown geom
  name or a missing CSV is an error naming the key.

The brake.  The brake torque command M_B is the control of the model's
brake actuator on the spin hinge (`wheel_brake` in the quarter car;
`mjtire.brakes`): it opposes the spin with up to M_B and holds the wheel at
rest with up to M_B, so braking to standstill never drives the wheel
backwards; ABS commands it as on a real car.  The model's motor actuator on
the hinge (`wheel_torque`) stays free for drive torque (ctrl 0 here).  The
torque in the timeseries is the one the brake applied.  With
`mechanism = "frictionloss"` the command is MuJoCo's `dof_frictionloss` of
the hinge instead (set every step; a model-wide value, so only for runs
with one MjData per model).

The initial state.  The vertical slides (joints along world z) are first
brought to static equilibrium on the tire's radial spring (heavily damped,
no spin, no lattice), then the car gets initial_speed_mps on its x slide and
the wheel omega = v / R_e, the clock starts at -pre_roll_s and the car rolls
freely to t = 0 where braking starts.  v0 in the summary is v_c at t = 0.

Outputs: `DIR/timeseries.csv` (t_s, v_c_mps, v_R_mps, slip, brake_torque_Nm,
Fx_N, Fy_N, Fz_N, Mz_Nm (forces on the rim), mu_eff = -road_Fx_N / Fz (the
road's friction force summed over the footprint), then omega_radps, x_m,
brake_command_Nm, road_Fx_N, and with the heat on HEAT_COLUMNS; rewritten atomically every CHECKPOINT_S of wall
time, so that a killed run keeps its rows up to there) and `DIR/summary.json` (stop_time_s, stop_distance_m,
mu_eff = (v0 - v1) / (g t), mean_slip, wheel_lockups = times the slip rose
above 0.5, sim_time_s, wall_time_s, energies and the resolved scenario).
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from .abs import ALGORITHMS, AbsError, AbsMeasurement
from .brakes import BRAKE_XML, Brake, find_brake
from .limits import check_footprint, check_scenario
from .mj_warnings import collected
from .mujoco_element import TireElement, TireElementError
from .params import ParameterError
from .scenario import (
    MODELS_DIR,
    ScenarioError,
    check_keys,
    number,
    read_scenario,
    resolve_path,
    tire_params,
)
from .surfaces import Surface
from .thermal_setup import (
    HEAT_COLUMNS,
    ThermalSetup,
    check_start,
    heat_columns,
    heat_summary,
    make_heat,
    thermal_setup,
    thermal_tire_params,
)
from .tire import Tire, TireError

G = 9.80665
COLUMNS = ["t_s", "v_c_mps", "v_R_mps", "slip", "brake_torque_Nm", "Fx_N", "Fy_N", "Fz_N", "Mz_Nm", "mu_eff",
           "omega_radps", "x_m", "brake_command_Nm", "road_Fx_N"]
LOCKUP_SLIP = 0.5
CHECKPOINT_S = 2.0
"""Wall-clock seconds between the timeseries checkpoints of `mjtire run`."""

_TOP = {"kind", "name", "description", "model", "vehicle", "stop", "brake", "abs", "tire", "footprint", "friction", "thermal",
        "surfaces"}
_ABS_KEYS = {"algorithm", "torque_step_Nm", "period_s", "target_slip", "initial_torque_Nm", "min_speed_mps",
             "hold_torque_Nm", "max_torque_Nm", "release_decel_mps2", "hold_decel_mps2", "release_steps",
             "reapply_fraction", "sampling"}


@dataclass
class VehicleResult:
    """A finished run: the timeseries (columns as `columns`) and the summary dict."""

    columns: list[str]
    rows: np.ndarray
    summary: dict[str, Any]
    element: TireElement | None = field(default=None, repr=False)

    def column(self, name: str) -> np.ndarray:
        return self.rows[:, self.columns.index(name)]


@dataclass(frozen=True)
class VehicleSetup:
    """The resolved scenario: what `run_vehicle` builds before stepping."""

    mjcf: Path
    body: str
    hinge: str | None
    timestep_s: float | None
    initial_speed_mps: float
    pre_roll_s: float
    output_dt_s: float
    stop_speed_mps: float | None
    stop_time_s: float | None
    brake_mode: str
    brake_torque_Nm: float
    lock_torque_Nm: float
    abs: dict
    brake_mechanism: str = "actuator"
    thermal: ThermalSetup = ThermalSetup()


def resolve(data: dict[str, Any], base_dir: Path) -> VehicleSetup:
    """Check the scenario's vehicle tables (ScenarioError on any problem)."""
    if data.get("kind") != "vehicle":
        raise ScenarioError("kind", f"must be 'vehicle' or 'car' for mjtire run, got {data.get('kind')!r}")
    check_keys(data, _TOP, "scenario")
    check_scenario(data)
    mdl = check_keys(data.get("model"), {"mjcf", "body", "hinge", "timestep_s"}, "model")
    mjcf = resolve_path(mdl.get("mjcf", "quarter_car/scene.xml"), base_dir, "model.mjcf", MODELS_DIR)
    body = mdl.get("body", "wheel")
    if not isinstance(body, str) or not body:
        raise ScenarioError("model.body", "must be a body name")
    hinge = mdl.get("hinge")
    if hinge is not None and not isinstance(hinge, str):
        raise ScenarioError("model.hinge", "must be a joint name")
    ts = number(mdl["timestep_s"], "model.timestep_s", 1e-6, 1e-2) if "timestep_s" in mdl else None
    veh = check_keys(data.get("vehicle"), {"initial_speed_mps", "pre_roll_s", "output_dt_s"}, "vehicle")
    v0 = number(veh.get("initial_speed_mps", 27.0), "vehicle.initial_speed_mps", 0.0, 100.0)
    pre = number(veh.get("pre_roll_s", 0.1), "vehicle.pre_roll_s", 0.0, 10.0)
    odt = number(veh.get("output_dt_s", 1e-3), "vehicle.output_dt_s", 1e-5, 1.0)
    stop = check_keys(data.get("stop"), {"speed_mps", "time_s"}, "stop")
    if not stop:
        raise ScenarioError("stop", "give speed_mps and/or time_s")
    sv = number(stop["speed_mps"], "stop.speed_mps", 0.0) if "speed_mps" in stop else None
    st = number(stop["time_s"], "stop.time_s", 0.0, 1e4) if "time_s" in stop else None
    if sv is not None and sv >= v0:
        raise ScenarioError("stop.speed_mps", f"must be below vehicle.initial_speed_mps = {v0:g}")
    brk = check_keys(data.get("brake"), {"mode", "torque_Nm", "lock_torque_Nm", "mechanism"}, "brake")
    mech = brk.get("mechanism", "actuator")
    if mech not in ("actuator", "frictionloss"):
        raise ScenarioError("brake.mechanism", f"must be 'actuator' or 'frictionloss', got {mech!r}")
    mode = brk.get("mode", "abs")
    if mode not in ("abs", "torque", "lock"):
        raise ScenarioError("brake.mode", f"must be 'abs', 'torque' or 'lock', got {mode!r}")
    if mode == "torque" and "torque_Nm" not in brk:
        raise ScenarioError("brake.torque_Nm", "is required for mode = 'torque'")
    bt = number(brk.get("torque_Nm", 0.0), "brake.torque_Nm", 0.0)
    lt = number(brk.get("lock_torque_Nm", 2.0e4), "brake.lock_torque_Nm", 0.0)
    ab = dict(check_keys(data.get("abs"), _ABS_KEYS, "abs"))
    if mode == "abs":
        alg = ab.get("algorithm", "known_slip")
        if alg not in ALGORITHMS:
            raise ScenarioError("abs.algorithm", f"must be one of {', '.join(ALGORITHMS)}, got {alg!r}")
        if ab.get("sampling", "instant") not in ("mean", "instant"):
            raise ScenarioError("abs.sampling", f"must be 'mean' or 'instant', got {ab['sampling']!r}")
        for k in _ABS_KEYS - {"algorithm", "release_steps", "sampling"}:
            if k in ab and not (k == "target_slip" and ab[k] == "auto"):
                number(ab[k], f"abs.{k}", 0.0)
        if "release_steps" in ab and not (isinstance(ab["release_steps"], int) and ab["release_steps"] >= 1):
            raise ScenarioError("abs.release_steps", f"must be an integer >= 1, got {ab['release_steps']!r}")
        if alg != "known_slip" and "target_slip" in ab:
            raise ScenarioError("abs.target_slip", f"is only for algorithm = 'known_slip', not {alg!r}")
    if st is None and sv is None:
        raise ScenarioError("stop", "give speed_mps and/or time_s")
    return VehicleSetup(mjcf, body, hinge, ts, v0, pre, odt, sv, st, mode, bt, lt, ab, mech,
                        thermal_setup(data))


def scenario_surfaces(data: dict[str, Any], base_dir: Path) -> dict[str, Surface]:
    """{geom name: Surface} from the scenario's [surfaces] tables (files resolved, laws built)."""
    table = data.get("surfaces")
    if table is None:
        return {}
    if not isinstance(table, dict):
        raise ScenarioError("surfaces", "must be a table of [surfaces.<geom name>] tables")
    out = {}
    for name, entry in table.items():
        prefix = f"surfaces.{name}."
        entry = dict(entry) if isinstance(entry, dict) else entry
        if isinstance(entry, dict) and entry.get("branches_csv"):
            entry["branches_csv"] = str(resolve_path(entry["branches_csv"], base_dir, prefix + "branches_csv"))
        try:
            surf = Surface.from_dict(entry, prefix)
            # Build the law now, so that a bad compound or file fails here.
            from .params import FrictionParams

            surf.law(FrictionParams(), None, prefix)
        except ParameterError as exc:
            raise ScenarioError(exc.field, exc.problem) from None
        out[name] = surf
    return out


def set_auto_target(controller, params, load_N: float, speed_mps: float) -> float | None:
    """Give a known-slip controller with target_slip = "auto" the tire's own s*
    (`mjtire.slip_target.optimum_slip` at the wheel's static load and the
    initial speed); returns it, or None when the controller needs none."""
    if getattr(controller, "target_slip", 0.0) is not None:
        return None
    from .slip_target import optimum_slip

    s = optimum_slip(params, load_N, max(speed_mps, 1.0))
    controller.set_target(s)
    return s


def make_controller(ab: dict, physics_dt_s: float, wheel_radius_m: float):
    """The ABS object of an [abs] table (target_slip "auto": see `set_auto_target`)."""
    alg = ab.get("algorithm", "known_slip")
    kw = {k: float(ab[k]) for k in ("torque_step_Nm", "period_s", "initial_torque_Nm", "max_torque_Nm") if k in ab}
    kw["sampling"] = ab.get("sampling", "instant")
    if alg == "known_slip":
        target = ab.get("target_slip", 0.05)
        if isinstance(target, str) and target != "auto":
            raise ScenarioError("abs.target_slip", f"must be a number or 'auto', got {target!r}")
        kw["target_slip"] = None if target == "auto" else float(target)  # auto: set_auto_target
    if alg == "wheel_decel":
        kw["wheel_radius_m"] = wheel_radius_m
        for k in ("release_decel_mps2", "hold_decel_mps2", "reapply_fraction"):
            if k in ab:
                kw[k] = float(ab[k])
        if "release_steps" in ab:
            kw["release_steps"] = ab["release_steps"]
    try:
        return ALGORITHMS[alg](physics_dt_s=physics_dt_s, **kw)
    except AbsError as exc:
        field_ = "abs.period_s" if "period" in str(exc) else "abs"
        raise ScenarioError(field_, str(exc)) from None


# -- model helpers ---------------------------------------------------------

def _slide_dofs(m: mujoco.MjModel, axis: int) -> list[int]:
    """DOFs of slide joints along a world axis (bodies assumed unrotated)."""
    out = []
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE:
            a = np.abs(m.jnt_axis[j])
            if a[axis] > 0.999:
                out.append(int(m.jnt_dofadr[j]))
    return out


def weight_dofs(m: mujoco.MjModel) -> tuple[list[int], np.ndarray]:
    """The DOFs that carry a vehicle's weight onto its tires, and for each a small step
    downwards, into the road: slide joints along world z (1 um), and a free joint's
    vertical translation (1 um) and its roll and pitch (1 urad; bodies assumed unrotated in
    the reference pose, where the free joint's local axes are the world's)."""
    dofs, steps = [], []
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            adr = int(m.jnt_dofadr[j])
            dofs += [adr + 2, adr + 3, adr + 4]
            steps += [-1e-6, 1e-6, 1e-6]
    for i in _slide_dofs(m, 2):
        dofs.append(i)
        steps.append(-1e-6 * float(np.sign(m.jnt_axis[m.dof_jntid[i]][2])))
    return dofs, np.array(steps)


def settle_vertical(m: mujoco.MjModel, d: mujoco.MjData, element: TireElement, max_time_s: float = 10.0) -> None:
    """Bring the vertical slides to rest on the tire's radial spring (no lattice, no spin),
    the other DOFs held: their static equilibrium (`static_on_tires`); where that finds none
    from the start (the wheel airborne, say), stepping with extra damping brings the wheel
    down (`_settle_by_stepping`) and the equilibrium is found from there.  Leaves d at rest
    at its time, forward-computed."""
    zd = _slide_dofs(m, 2)
    if zd:
        static_or_after(m, d, [element], lambda: _settle_by_stepping(m, d, element, zd, max_time_s))


def static_or_after(m: mujoco.MjModel, d: mujoco.MjData, elements, fallback) -> None:
    """d at rest in its static equilibrium on the tires (`static_on_tires`); where that is
    not found from d's positions, after `fallback()` (which brings the tires down onto the
    road: stepping, say), from where that leaves d.  Leaves d forward-computed."""
    d.qvel[:] = 0
    if not static_on_tires(m, d, elements):
        fallback()
        d.qvel[:] = 0
        static_on_tires(m, d, elements)
    mujoco.mj_forward(m, d)


def _net_force(m: mujoco.MjModel, d: mujoco.MjData, elements, dofs: list[int]) -> np.ndarray:
    """The net generalized force on `dofs` at rest (qvel = 0): each tire's normal load at its
    wheel centre (the radial spring), gravity, the model's springs and constraints."""
    mujoco.mj_forward(m, d)
    d.qfrc_applied[:] = 0
    for el in elements:
        force = np.array([0.0, 0.0, el.normal_load_N(d)])
        mujoco.mj_applyFT(m, d, force, np.zeros(3), d.xpos[el.body_id], el.body_id, d.qfrc_applied)
    mujoco.mj_forward(m, d)
    return (d.qfrc_smooth + d.qfrc_constraint)[dofs]


def static_on_tires(m: mujoco.MjModel, d: mujoco.MjData, elements, max_iter: int = 30) -> bool:
    """Newton on the weight-carrying DOFs (`weight_dofs`), from d's positions, velocities
    zero and the other DOFs held, until their net force (`_net_force`) is below 1e-9 of the
    model's weight; True when found (d holds it), else False with d's positions as they
    were; qfrc_applied is left zero either way (call mj_forward before using d).  The
    Jacobian is taken by differences of `weight_dofs`' steps downwards (the radial springs
    and the model's springs are linear in them; a wheel that just touches the road, as a
    model's reference pose may have it, then feels its spring)."""
    dofs, steps = weight_dofs(m)
    if not dofs:
        return False
    q0 = d.qpos.copy()
    tol = 1e-9 * max(float(np.sum(m.body_mass)) * float(np.linalg.norm(m.opt.gravity)), 1.0)
    q, v, n = q0.copy(), np.zeros(m.nv), len(dofs)
    try:
        for _ in range(max_iter):
            d.qpos[:] = q
            f = _net_force(m, d, elements, dofs)
            if not np.all(np.isfinite(f)):
                break
            if np.max(np.abs(f)) <= tol:
                return True
            J = np.empty((n, n))
            for j in range(n):
                d.qpos[:] = q
                v[:] = 0.0
                v[dofs[j]] = steps[j]
                mujoco.mj_integratePos(m, d.qpos, v, 1.0)
                J[:, j] = (_net_force(m, d, elements, dofs) - f) / steps[j]
            if not np.all(np.isfinite(J)) or abs(np.linalg.det(J)) < 1e-12 * max(np.max(np.abs(J)), 1e-300) ** n:
                break  # no stiffness against the load: airborne, or a slide without a spring
            v[:] = 0.0
            v[dofs] = -np.linalg.solve(J, f)
            mujoco.mj_integratePos(m, q, v, 1.0)
        d.qpos[:] = q0
        return False
    finally:
        d.qfrc_applied[:] = 0


def _settle_by_stepping(m, d, element, zd, max_time_s) -> None:
    """Step the vertical slides to rest under extra (implicit) damping, critical for the first
    slide's mass on the tire's radial spring, the tire's normal force applied through
    qfrc_applied and the other DOFs' velocities zeroed each step; the damping and d's time are
    restored afterwards, qfrc_applied left zero."""
    saved_damp = m.dof_damping.copy()
    saved_time = d.time
    k = element.tire.params.radial_stiffness_N_per_m
    mass = float(sum(m.body_subtreemass[m.dof_bodyid[i]] for i in zd[:1]))
    m.dof_damping[zd] = 2.0 * math.sqrt(k * max(mass, 1.0))
    others = [i for i in range(m.nv) if i not in zd]
    force, torque = np.zeros(3), np.zeros(3)
    try:
        t_end = d.time + max_time_s
        while d.time < t_end:
            # The load at this step's positions, applied between the step's halves (the applied
            # forces enter only its second): one forward pass a step instead of two.
            mujoco.mj_step1(m, d)
            d.qfrc_applied[:] = 0
            force[2] = element.normal_load_N(d)
            mujoco.mj_applyFT(m, d, force, torque, d.xpos[element.body_id], element.body_id, d.qfrc_applied)
            mujoco.mj_step2(m, d)
            d.qvel[others] = 0
            if d.time - saved_time > 0.2 and all(abs(v) < 1e-7 for v in d.qvel[zd].tolist()):
                break
    finally:
        m.dof_damping[:] = saved_damp
        d.qfrc_applied[:] = 0
        d.time = saved_time


def _fail_on_warnings(d: mujoco.MjData) -> None:
    for i, w in enumerate(d.warning):
        if w.number:
            name = mujoco.mjtWarning(i).name
            raise ScenarioError("model", f"MuJoCo warning {name} at t = {d.time:.4f} s")


# -- the run ---------------------------------------------------------------

class Plant:
    """One vehicle in the runner's loop (`run_loop`): the quarter car, or a car (`mjtire.maneuvers`).

    The loop calls, in order: `installed()` (a context manager around the
    whole run), `pre_step()` before each of `n_pre` pre-roll steps, `start()`
    at t = 0, then per step `control(t)` (write data.ctrl), mj_step,
    `after_step()`, `speed_mps()` (the stop test), `row(t)` at each output
    step, and `summary(...)` at the end.  `columns` names the row entries.
    """

    columns: list[str]
    n_pre: int = 0

    def installed(self):  # pragma: no cover - interface
        raise NotImplementedError

    def pre_step(self) -> None:
        pass


def run_loop(model: mujoco.MjModel, data: mujoco.MjData, plant, stop_speed_mps: float | None,
             stop_time_s: float | None, output_dt_s: float, est_total_s: float, recorder=None,
             progress: Callable[[float], None] | None = None,
             checkpoint: Callable[[list[tuple]], None] | None = None,
             checkpoint_s: float = CHECKPOINT_S) -> tuple[np.ndarray, dict[str, Any]]:
    """The one stepping loop of every vehicle: pre-roll, then control, step and record until a stop.

    Stops when the plant's speed falls to stop_speed_mps (0: at rest, |v| <
    0.01 m/s) or at stop_time_s after t = 0.  Returns the rows and
    {stop_reason, steps, t0}.  `checkpoint(rows)` (the rows so far) is called
    every `checkpoint_s` of wall time and once more if the run is interrupted
    or fails, so that a killed run keeps its timeseries up to there.
    """
    dt = float(model.opt.timestep)
    out_every = max(int(round(output_dt_s / dt)), 1)
    rows: list[tuple] = []
    t_limit = stop_time_s if stop_time_s is not None else math.inf
    at_rest = stop_speed_mps is not None and stop_speed_mps == 0.0
    stop_reason, step = "time", 0
    next_checkpoint = time.monotonic() + checkpoint_s
    try:
        with plant.installed(), collected() as warns:
            for _ in range(plant.n_pre):
                plant.pre_step()
                t_step = data.time  # MuJoCo resets the data (and its clock) on a bad state
                mujoco.mj_step(model, data)
                warns.check(t_step)
            mujoco.mj_forward(model, data)  # wrench at t = 0 (extra forward: no advance happens twice)
            t0 = data.time
            plant.start()
            while True:
                t_step = data.time - t0
                plant.control(t_step)
                mujoco.mj_step(model, data)
                warns.check(t_step)
                plant.after_step()
                step += 1
                v_now = plant.speed_mps()
                t_now = data.time - t0
                done = False
                if stop_speed_mps is not None and (v_now <= stop_speed_mps if not at_rest else abs(v_now) < 0.01):
                    done, stop_reason = True, "speed"
                if t_now >= t_limit - 1e-12:
                    done, stop_reason = True, ("time" if not done else stop_reason)
                if step % out_every == 0 or done:
                    row = plant.row(t_now)
                    rows.append(row)
                    if recorder is not None:
                        recorder.log_step(t_now, dict(zip(plant.columns, row)), data, plant.recorded_element)
                    if progress is not None and est_total_s > 0 and math.isfinite(est_total_s):
                        progress(min(t_now / est_total_s, 1.0))
                    if checkpoint is not None and time.monotonic() >= next_checkpoint:
                        checkpoint(rows)
                        if recorder is not None and hasattr(recorder, "flush"):
                            recorder.flush()
                        next_checkpoint = time.monotonic() + checkpoint_s
                if done:
                    break
                if not math.isfinite(v_now):
                    raise TireError(f"car speed went non-finite at t = {t_now:.4f} s")
            _fail_on_warnings(data)
    except BaseException:
        if checkpoint is not None:
            checkpoint(rows)  # interrupted or failed: keep what was computed
        raise
    finally:
        if recorder is not None:
            recorder.close()  # writes the footer even when the run fails or is interrupted
    mujoco.mj_forward(model, data)
    if progress is not None:
        progress(1.0)
    arr = np.array(rows, dtype=float).reshape(-1, len(plant.columns))
    return arr, {"stop_reason": stop_reason, "steps": step + plant.n_pre, "t0": t0}


class QuarterCar(Plant):
    """The quarter car of MODEL.md section 8 as a vehicle with one wheel (its x slide the car)."""

    columns = COLUMNS

    def __init__(self, model, data, element: TireElement, setup: VehicleSetup):
        self.model, self.data, self.element, self.setup = model, data, element, setup
        # The data's arrays read every step, kept as views (an MjData attribute costs 0.3 us an access).
        self._qpos, self._qvel, self._ctrl = data.qpos, data.qvel, data.ctrl
        self._actuator_force, self._qfrc_constraint = data.actuator_force, data.qfrc_constraint
        self.recorded_element = element
        self.tire = element.tire
        self.dt = float(model.opt.timestep)
        self.R = self.tire.rolling_radius_m
        self.hinge_dof = int(model.jnt_dofadr[element.joint_id])
        self.brake = None
        if setup.brake_mechanism == "actuator":
            a = find_brake(model, element.joint_id)
            if a < 0:
                raise ScenarioError("brake.mechanism", f"the model has no mjtire brake actuator on hinge "
                                    f"{element.hinge!r}: add <general joint=\"{element.hinge}\" {BRAKE_XML}/>, or "
                                    f"set brake.mechanism = 'frictionloss'")
            self.brake = Brake(model, data, a)
            self.brake_gear = float(model.actuator_gear[a, 0])
        xd = _slide_dofs(model, 0)
        if len(xd) != 1:
            raise ScenarioError("model.mjcf", f"expected one slide joint along world x for the car, found {len(xd)}")
        self.x_dof = xd[0]
        self.x_qpos = int(model.jnt_qposadr[[j for j in range(model.njnt) if model.jnt_dofadr[j] == self.x_dof][0]])
        self.car_mass = float(model.body_subtreemass[model.dof_bodyid[self.x_dof]])
        self.controller = make_controller(setup.abs, self.dt, self.R) if setup.brake_mode == "abs" else None
        self.min_speed = float(setup.abs.get("min_speed_mps", 0.0))
        self.n_pre = int(round(setup.pre_roll_s / self.dt))
        self.brake_work, self.lockups, self._above = 0.0, 0, False
        self.heat_row: tuple[float, ...] = ()  # HEAT_COLUMNS as of the ring's last step (heat on)
        self.command, self.held = 0.0, None
        # The tire's heat (mjtire.thermal_setup): fed from t = 0 on, T0 follows the tread's surface.
        self.heat = make_heat(self.tire, setup.thermal)
        self.heat_initial = self.heat.temperatures_C() if self.heat is not None else None
        if self.heat is not None:  # the recorder draws the ring and the footprint's temperatures too
            from .recording_heat import WithHeat

            self.columns = COLUMNS + HEAT_COLUMNS
            self.recorded_element = WithHeat(element, self.heat)

    def initial_state(self) -> None:
        m, d, s = self.model, self.data, self.setup
        mujoco.mj_resetData(m, d)
        mujoco.mj_forward(m, d)
        settle_vertical(m, d, self.element)
        d.qvel[self.x_dof] = s.initial_speed_mps
        d.qvel[self.hinge_dof] = s.initial_speed_mps / self.R
        d.time = -s.pre_roll_s
        m.dof_frictionloss[self.hinge_dof] = 0.0
        # Rigid suspension, no load transfer: the tire carries the whole quarter car.
        self.auto_target_slip = set_auto_target(self.controller, self.tire.params, self.car_mass * G,
                                                s.initial_speed_mps)

    def installed(self):
        stack = contextlib.ExitStack()
        stack.enter_context(self.element.installed())
        if self.brake is not None:
            stack.enter_context(self.brake.installed())
        return stack

    def start(self) -> None:
        self.v0 = float(self.element.kinematics().v_c_mps)
        self.x0 = float(self.data.qpos[self.x_qpos])
        self.rim0 = self.tire.energy.rim_work_J
        self.tire_work0 = (self.tire.energy.friction_J, self.tire.energy.body_damping_J)
        self.ke0 = _kinetic(self.model, self.data)
        if self.heat is not None:
            self.heat.start(self.tire)
            self.heat_row = heat_columns(self.heat)

    def speed_mps(self) -> float:
        return float(self._qvel[self.x_dof])

    def control(self, t: float) -> None:
        el, s = self.element, self.setup
        if s.brake_mode == "abs":
            c = self.controller
            meas, v_c = abs_measurement(el, float(self._qvel[self.hinge_dof]), c)
            if v_c >= self.min_speed or self.min_speed == 0.0:
                self.command = c.update(t, meas)
            else:
                if self.held is None:
                    self.held = float(s.abs.get("hold_torque_Nm", c.torque_Nm))
                self.command = self.held
        elif s.brake_mode == "torque":
            self.command = s.brake_torque_Nm
        else:
            self.command = s.lock_torque_Nm
        if self.brake is not None:
            self._ctrl[self.brake.actuator_id] = self.command
        else:
            self.model.dof_frictionloss[self.hinge_dof] = self.command
        self._w_before = float(self._qvel[self.hinge_dof])

    def after_step(self) -> None:
        w_after = float(self._qvel[self.hinge_dof])
        # The torque the brake applied over the step, > 0 opposing forward spin.
        if self.brake is not None:
            self.brake_torque = -float(self._actuator_force[self.brake.actuator_id]) * self.brake_gear
        else:
            self.brake_torque = -float(self._qfrc_constraint[self.hinge_dof])
        self.brake_work += self.brake_torque * 0.5 * (self._w_before + w_after) * self.dt
        s = self.element.slip.slip_ratio
        if s > LOCKUP_SLIP and not self._above:
            self.lockups += 1
        self._above = s > LOCKUP_SLIP
        self._w_after = w_after
        # The ring's temperatures change only at its own steps: the row's columns are taken then
        # (their means cost 10 us, a fifth of the loop's Python, when taken every row).
        if self.heat is not None and self.heat.after_advance(self.tire, self.dt):
            self.heat_row = heat_columns(self.heat)

    def row(self, t_now: float) -> tuple:
        f, slip = self.element.force, self.element.slip
        fz = float(f.fz_N)
        # mu_eff from the road's friction force: the rim force (Fx_N) also carries the belt's
        # inertia through the rim springs, tens of kN for a few ms when a wheel locks.
        road = float(f.road_fx_N)
        return (t_now, slip.v_c_mps, slip.v_R_mps, slip.slip_ratio, abs(self.brake_torque),
                float(f.fx_N), float(f.fy_N), fz, float(f.mz_Nm), (-road / fz if fz > 0 else 0.0),
                self._w_after, float(self._qpos[self.x_qpos]) - self.x0, self.command, road,
                *self.heat_row)

    def summary(self, arr: np.ndarray, info: dict, wall: float, scenario: dict) -> dict[str, Any]:
        m, d, setup, tire = self.model, self.data, self.setup, self.tire
        t_stop = float(d.time - info["t0"])
        v1 = float(d.qvel[self.x_dof])
        ke1 = _kinetic(m, d)
        v0 = self.v0
        if self.heat is not None:
            self.heat.flush(tire)
        return {
            "stop_time_s": t_stop,
            "stop_distance_m": float(d.qpos[self.x_qpos]) - self.x0,
            "stop_reason": info["stop_reason"],
            "v0_mps": v0,
            "v1_mps": v1,
            "mu_eff": (v0 - v1) / (G * t_stop) if t_stop > 0 else 0.0,
            "mean_slip": float(np.mean(arr[:, 3])) if len(arr) else 0.0,
            "wheel_lockups": self.lockups,
            "sim_time_s": float(setup.pre_roll_s + t_stop),
            "wall_time_s": wall,
            "real_time_factor": float((setup.pre_roll_s + t_stop) / wall) if wall > 0 else None,
            "physics_steps": info["steps"],
            "timestep_s": self.dt,
            "car_mass_kg": self.car_mass,
            "energy": {"kinetic_lost_J": self.ke0 - ke1, "brake_work_J": self.brake_work,
                       "tire_rim_work_J": float(tire.energy.rim_work_J - self.rim0),
                       "tire_friction_J": float(tire.energy.friction_J),
                       "tire_body_damping_J": float(tire.energy.body_damping_J)},
            "thermal": heat_summary(self.heat, self.heat_initial, tire, self.tire_work0),
            "brake_mode": setup.brake_mode,
            "brake_mechanism": setup.brake_mechanism,
            "abs_algorithm": setup.abs.get("algorithm", "known_slip") if setup.brake_mode == "abs" else None,
            "scenario": {**scenario, "model": {**(scenario.get("model") or {}), "mjcf": str(setup.mjcf)}},
        }


def abs_measurement(element: TireElement, omega_radps: float, controller) -> tuple[AbsMeasurement, float]:
    """What an ABS controller measures on a wheel after the last step, and the wheel's
    speed over the road v_c (m/s): its slip, the braking friction (the road's friction
    force summed over the footprint, >= 0 braking), its spin omega_radps and v_c, which
    the wheel-deceleration algorithm does without.  Before the first step: no slip, no force."""
    slip, force = element.slip, element.force
    v_c = slip.v_c_mps if slip is not None else element.kinematics().v_c_mps
    meas = AbsMeasurement(slip=slip.slip_ratio if slip is not None else 0.0,
                          braking_force_N=max(-float(force.road_fx_N), 0.0) if force is not None else 0.0,
                          omega_radps=omega_radps, car_speed_mps=v_c if controller.name != "wheel_decel" else None)
    return meas, v_c


def load_model(mjcf: Path, timestep_s: float | None) -> tuple[mujoco.MjModel, mujoco.MjData]:
    try:
        model = mujoco.MjModel.from_xml_path(str(mjcf))
    except Exception as exc:  # compile errors: one line
        raise ScenarioError("model.mjcf", f"{mjcf}: {str(exc).splitlines()[0] if str(exc) else exc}") from None
    if timestep_s is not None:
        model.opt.timestep = timestep_s
    return model, mujoco.MjData(model)


def run_vehicle(scenario: dict[str, Any], base_dir: str | Path = ".", recorder=None,
                progress: Callable[[float], None] | None = None,
                checkpoint: Callable[[list[str], list[tuple]], None] | None = None) -> VehicleResult:
    """Run a kind = "vehicle" (quarter car) or kind = "car" scenario (dict, as from TOML).

    recorder: None or an object with `log_step(t, row_dict, data, element)`
    (called every output step) and `close()` (called at the end).
    progress: None or `progress(fraction)` with fraction in [0, 1].
    checkpoint: None or `checkpoint(columns, rows)`, the rows so far, every
    CHECKPOINT_S of wall time and when the run is interrupted or fails.
    """
    if isinstance(scenario, dict) and scenario.get("kind") == "car":
        from .maneuvers import run_car

        with collected() as warns:  # the car's setup; run_loop collects its own
            result = run_car(scenario, Path(base_dir), recorder=recorder, progress=progress, checkpoint=checkpoint)
            warns.check(0.0)
        return result
    base_dir = Path(base_dir)
    setup = resolve(scenario, base_dir)
    params = thermal_tire_params(tire_params(scenario, base_dir, check_temperature=not setup.thermal.enabled),
                                 setup.thermal)
    surfaces = scenario_surfaces(scenario, base_dir)
    wall0 = time.perf_counter()
    model, data = load_model(setup.mjcf, setup.timestep_s)
    tire = Tire(params)
    try:
        element = TireElement(model, data, tire, body=setup.body, hinge=setup.hinge, surfaces=surfaces)
    except TireElementError as exc:
        if str(exc).startswith("surfaces."):
            f, _, problem = str(exc).partition(": ")
            raise ScenarioError(f, problem) from None
        f = "model.body" if "no body" in str(exc) else ("model.timestep_s" if "timestep" in str(exc) else "model")
        raise ScenarioError(f, str(exc)) from None
    plant = QuarterCar(model, data, element, setup)
    try:
        with collected() as warns:
            plant.initial_state()
            warns.check(data.time)
    except TireError as exc:  # the model as loaded, before any step: a model error
        raise ScenarioError("model.mjcf", f"{setup.mjcf.name}: {exc}") from None
    # The footprint at the model's static load, against the tire (a sweep checks its loads likewise).
    check_footprint(params, element.kinematics().normal_load_N, "footprint.pressure_Pa")
    v_stop, t_limit = setup.stop_speed_mps, setup.stop_time_s
    est_total = (setup.initial_speed_mps - (v_stop or 0.0)) / (0.9 * G) if v_stop is not None else t_limit
    est_total = min(est_total, t_limit if t_limit is not None else math.inf)
    arr, info = run_loop(model, data, plant, v_stop, t_limit, setup.output_dt_s, est_total, recorder, progress,
                         None if checkpoint is None else (lambda rows: checkpoint(plant.columns, rows)))
    summary = plant.summary(arr, info, time.perf_counter() - wall0, scenario)
    if plant.auto_target_slip is not None:
        summary["abs_target_slip"] = plant.auto_target_slip
    return VehicleResult(plant.columns, arr, summary, element)


def _kinetic(m: mujoco.MjModel, d: mujoco.MjData) -> float:
    """Kinetic energy of the MuJoCo bodies (0.5 v' M v), J."""
    Mv = np.zeros(m.nv)
    mujoco.mj_mulM(m, d, Mv, d.qvel)
    return 0.5 * float(d.qvel @ Mv)


def _rig_run(args, data: dict, path: Path) -> int:
    """A parking or transient run (a tire on the rig, no MuJoCo): the module's spec, run and
    report (`mjtire.parking`, `mjtire.transient`), with the checks and outputs of every run."""
    import importlib

    from .io import check_output_dir, write_csv_atomic, write_json_atomic

    kind = data["kind"]
    mod = importlib.import_module(f".{kind}", __package__)
    spec = mod.spec_from_dict(data, path.parent)
    if getattr(args, "rrd", None):
        raise ScenarioError("--rrd", f"recording a {kind} run is not supported")
    check_output_dir(args.out, "--out")
    rows, summary = mod.RUN(spec)
    out = Path(args.out)
    write_csv_atomic(out / mod.CSV_NAME, mod.COLUMNS, rows.tolist())
    summary["scenario"] = data
    write_json_atomic(out / "summary.json", summary)
    print(mod.report(out, path.name, spec, rows, summary))
    return 0


def run_main(args) -> int:
    """`mjtire run SCENARIO.toml --out DIR [--set k=v ...] [--rrd FILE]`."""
    from .io import check_output_dir, check_output_file, write_csv_atomic, write_json_atomic

    path = Path(args.scenario)
    data = read_scenario(path, list(getattr(args, "overrides", []) or []))
    if data.get("kind") in ("parking", "transient"):
        return _rig_run(args, data, path)
    is_car = data.get("kind") == "car"
    # A bad key, value or output path exits before anything runs.
    if is_car:
        from .maneuvers import resolve_car

        resolve_car(data, path.parent)
    else:
        setup = resolve(data, path.parent)
        check_start(setup.thermal, tire_params(data, path.parent, check_temperature=not setup.thermal.enabled).friction)
        scenario_surfaces(data, path.parent)
    check_output_dir(args.out, "--out")
    if getattr(args, "rrd", None):
        check_output_file(args.rrd, "--rrd")
    recorder = None
    if getattr(args, "rrd", None):
        recorder = _make_recorder(args.rrd, data)
    from .progress import progress_bar

    out = Path(args.out)

    def checkpoint(columns, rows):
        write_csv_atomic(out / "timeseries.csv", columns, [list(r) for r in rows])

    with progress_bar(None, path.stem) as bar:
        result = run_vehicle(data, path.parent, recorder=recorder, progress=bar.set, checkpoint=checkpoint)
    write_csv_atomic(out / "timeseries.csv", result.columns, result.rows.tolist())
    write_json_atomic(out / "summary.json", result.summary)
    s = result.summary
    if is_car:
        figs = {k: v for k, v in s["maneuver"].items() if isinstance(v, (int, float, bool)) and v is not None}
        brake = (f"stop {s['stop_distance_m']:.2f} m in {s['stop_time_s']:.3f} s, mean decel {s['mean_decel_mps2']:.2f} "
                 f"m/s^2, " if s.get("stop_distance_m") is not None else "")
        print(f"{path.name}: {brake}max a_y {s['max_lateral_accel_mps2']:.2f} m/s^2, "
              + ", ".join(f"{k} {v:.4g}" if not isinstance(v, bool) else f"{k} {v}" for k, v in figs.items())
              + f"; RTF {s['real_time_factor']:.2f} -> {out}")
        return 0
    print(f"{path.name}: {s['v0_mps']:.2f} -> {s['v1_mps']:.2f} m/s in {s['stop_time_s']:.3f} s, "
          f"{s['stop_distance_m']:.2f} m, mu_eff {s['mu_eff']:.3f}, mean slip {s['mean_slip']:.3f}, "
          f"lockups {s['wheel_lockups']}, wall {s['wall_time_s']:.1f} s -> {out}")
    return 0


def _make_recorder(rrd: str, scenario: dict):
    """A Rerun recorder (mjtire.recording.make_recorder) for --rrd."""
    from .recording import make_recorder

    return make_recorder(rrd, kind="car" if scenario.get("kind") == "car" else "vehicle")
