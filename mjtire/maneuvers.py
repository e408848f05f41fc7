"""Car runs: the `kind = "car"` scenario of `mjtire run` (the sedan on four tires).

    mjtire run scenarios/car_abs_100kmh.toml --out out/abs [--set brake.decel_mps2=6] [--rrd out/abs.rrd]

The car runs through the same loop as the quarter car (`mjtire.vehicle.run_loop`),
as a vehicle with four wheels.  Wheels are called fl, fr, rl, rr.  `--rrd`
records the run for Rerun (`mjtire.recording_car.CarRecorder`: the car and
its wheels in 3D, the tire forces, the path, the footprints and the plots).

Scenario contract (tables; unknown keys are errors naming them, exit 2):

- `[model]` mjcf (default "sedan/scene.xml", relative to the scenario or to
  `models/`), timestep_s (default 0.002), wheels ({fl = "front_left_wheel",
  ...}: the wheel bodies; default the sedan's), threads (the tires' kernels
  run on that many threads; default the cores, at most 4; the results are
  the same bits whatever the number).
- `[car]` initial_speed_mps, pre_roll_s (0.3: settles the tires rolling
  before t = 0), output_dt_s (0.01).
- `[stop]` speed_mps (0: at rest) and/or time_s (after t = 0).
- `[tires]` the `[tire]` keys of the quarter car (preset or size,
  inflation_Pa, fidelity, temperature_C, ..., lattice, tread) with its
  `footprint` and `friction` as sub-tables; `[tires.fl]` etc. override them
  per wheel.
- `[surfaces.<geom>]` friction per road geom (`mjtire.surfaces`).
- `[steer]` kind = "none" | "step" | "ramp" | "sine_dwell" | "table" |
  "path"; amplitude_deg (road-wheel angle, > 0 steers left), start_s;
  step: rise_s; ramp: rate_degps; sine_dwell: frequency_Hz, dwell_s;
  table: times_s, angles_deg; path: path = "circle" | "double_lane_change" |
  "points", radius_m and direction ("left" | "right") for a circle,
  points_xy_m for "points", margin_m (0.1: the double lane change's line
  keeps the body that far inside the sections); follower = "pure_pursuit" (lookahead_time_s,
  min_lookahead_m) | "feedforward" (understeer_deg_per_g, gain_radpm,
  lookahead_m, preview_s: `mjtire.drivers.FeedforwardFollower`); any kind:
  hold_s (from then on the steer is held at its value: ISO 7975's fixed
  steering wheel while braking).
- `[speed]` target_mps (default the initial speed), ramp_mps2,
  ramp_start_s, max_target_mps, kp_per_s, ki_per_s2, max_torque_Nm, driven
  = "front" | "rear" | "all", until_s (the drive is released then, and
  always once the brake starts).
- `[brake]` mode = "none" | "pedal" | "abs" | "lock", start_s, pedal:
  decel_mps2 or torque_Nm (total), front_share (0.7), rise_s (0.1); lock:
  lock_torque_Nm (20000); abs: the four channels of `[abs]`.
- `[abs]` the quarter car's keys (algorithm, torque_step_Nm, period_s,
  target_slip, ...), `[abs.fl]` etc. per wheel; each wheel's controller sees
  its own slip, friction force, spin and wheel-centre speed; rear_select_low
  = true gives both rear wheels the lower of their two torques (production
  ABS's select-low, for stability on mu-split).

Signs (ISO 8855; MODEL.md section 1 per wheel): x forward, y left, yaw
counter-clockwise; steer > 0 turns left; a_y > 0 towards the left; sideslip
beta = atan2(v_y, v_x) at the CG; a wheel's slip > 0 braking, slip angle >
0 when its velocity points left of its heading, Fx < 0 braking.

Outputs: `timeseries.csv` (`car_columns()`: t_s, x_m, y_m, yaw_rad, v_mps,
vx_mps, vy_mps, yaw_rate_radps, ax_mps2, ay_mps2, sideslip_deg, steer_deg,
then per wheel w_slip, w_slip_angle_deg, w_Fx_N, w_Fy_N, w_Fz_N, w_Mz_Nm,
w_brake_torque_Nm, w_drive_torque_Nm, w_omega_radps, and with the heat on
w_surface_C, w_surface_max_C, w_bulk_C, w_carcass_C; positions of the CG;
accelerations the mean over each output interval, in the heading frame) and
`summary.json` (stop_distance_m, stop_time_s, mean_decel_mps2 from the
brake start, max_lateral_accel_mps2, yaw_rate_steady_radps, the maneuver's
figures under `maneuver`, sim_time_s, wall_time_s, real_time_factor,
wall_setup_s (the one-off start: model, tires, kernels compiled or loaded,
static loads, wall_abs_target_s of ABS target sweeps), wall_stepping_s and
stepping_real_time_factor (the pre-roll and run alone), and
`car`: mass_kg, wheelbase_m, track_m, cg_height_m, yaw_inertia_kgm2,
static_wheel_loads_N).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from scipy.optimize import lsq_linear

from .brakes import is_brake, is_motor, joint_actuators
from .car import Wheel, attach
from .drivers import (
    BrakePedal,
    CarState,
    DriverError,
    FeedforwardFollower,
    PurePursuit,
    RampSteer,
    SineDwellSteer,
    SpeedController,
    StepSteer,
    TableSteer,
    ackermann_steer,
)
from .limits import check_scenario
from .mujoco_element import TireElementError
from .scenario import MODELS_DIR, ScenarioError, check_keys, number, resolve_path, tire_params
from .slip_target import optimum_slips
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
from .vehicle import (
    _ABS_KEYS,
    G,
    VehicleResult,
    abs_measurement,
    load_model,
    make_controller,
    run_loop,
    scenario_surfaces,
    static_or_after,
)

WHEELS = ("fl", "fr", "rl", "rr")
SEDAN_WHEELS = {"fl": "front_left_wheel", "fr": "front_right_wheel", "rl": "rear_left_wheel", "rr": "rear_right_wheel"}
WHEEL_COLUMNS = ["slip", "slip_angle_deg", "Fx_N", "Fy_N", "Fz_N", "Mz_Nm", "brake_torque_Nm", "drive_torque_Nm",
                 "omega_radps"]
BODY_COLUMNS = ["t_s", "x_m", "y_m", "yaw_rad", "v_mps", "vx_mps", "vy_mps", "yaw_rate_radps", "ax_mps2", "ay_mps2",
                "sideslip_deg", "steer_deg"]
FOLLOWERS = ("pure_pursuit", "feedforward")
DLC_START_M = 20.0  # where the double lane change's first section begins (world x)
STEER_KINDS = ("none", "step", "ramp", "sine_dwell", "table", "path")
BRAKE_MODES = ("none", "pedal", "abs", "lock")
_TOP = {"kind", "name", "description", "model", "car", "stop", "tires", "surfaces", "steer", "speed", "brake", "abs",
        "thermal"}
_TIRE_TABLES = ("footprint", "friction", "lattice", "tread")
_STEER_KEYS = {"kind", "amplitude_deg", "start_s", "rise_s", "rate_degps", "frequency_Hz", "dwell_s", "times_s",
               "angles_deg", "path", "radius_m", "direction", "points_xy_m", "lookahead_time_s", "min_lookahead_m",
               "hold_s", "follower", "lookahead_m", "gain_radpm", "understeer_deg_per_g", "preview_s",
               "margin_m"}
_SPEED_KEYS = {"target_mps", "ramp_mps2", "ramp_start_s", "max_target_mps", "kp_per_s", "ki_per_s2", "max_torque_Nm",
               "driven", "until_s"}
_BRAKE_KEYS = {"mode", "start_s", "decel_mps2", "torque_Nm", "front_share", "rise_s", "lock_torque_Nm"}


def _custom_numeric(model: mujoco.MjModel, name: str, default: float) -> float:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
    return float(model.numeric_data[model.numeric_adr[i]]) if i >= 0 else default


def car_columns(heat: bool = False) -> list[str]:
    """The car's timeseries columns; with the heat on, each wheel's HEAT_COLUMNS after them."""
    cols = BODY_COLUMNS + [f"{w}_{c}" for w in WHEELS for c in WHEEL_COLUMNS]
    return cols + [f"{w}_{c}" for w in WHEELS for c in HEAT_COLUMNS] if heat else cols


def _unknown_wheel(where: str, key: str) -> ScenarioError:
    return ScenarioError(f"{where}.{key}", f"unknown wheel (wheels: {', '.join(WHEELS)})")


def _deep_merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def wheel_tire_params(tires: dict, wheel: str, base_dir: Path, check_temperature: bool = True):
    """TireParams of one wheel: [tires] merged with [tires.<wheel>] (errors name the scenario key;
    check_temperature as in `scenario.tire_params`)."""
    base = {k: v for k, v in tires.items() if k not in WHEELS}
    merged = _deep_merge(base, tires.get(wheel) or {})
    prefix = f"tires.{wheel}." if wheel in tires else "tires."
    sc = {"tire": {k: v for k, v in merged.items() if k not in ("footprint", "friction")}}
    for k in ("footprint", "friction"):
        if k in merged:
            sc[k] = merged[k]
    try:
        return tire_params(sc, base_dir, check_temperature)
    except ScenarioError as exc:
        f = exc.field
        f = f[len("tire."):] if f.startswith("tire.") else f
        raise ScenarioError(prefix + f, exc.problem) from None


@dataclass(frozen=True)
class CarSetup:
    """The resolved car scenario (the tables after checking; see the module docstring)."""

    mjcf: Path
    timestep_s: float
    wheel_bodies: dict
    initial_speed_mps: float
    pre_roll_s: float
    output_dt_s: float
    stop_speed_mps: float | None
    stop_time_s: float | None
    steer: dict
    speed: dict | None
    brake: dict
    abs: dict
    threads: int = 1
    thermal: ThermalSetup = ThermalSetup()


def _check_number_keys(table: dict, where: str, keys, minimum=None) -> None:
    for k in keys:
        if k in table:
            number(table[k], f"{where}.{k}", minimum)


def resolve_car(data: dict[str, Any], base_dir: Path) -> CarSetup:
    """Check a car scenario's tables (ScenarioError naming the key on any problem)."""
    check_keys(data, _TOP, "scenario")
    check_scenario(data)
    mdl = check_keys(data.get("model"), {"mjcf", "timestep_s", "wheels", "threads"}, "model")
    threads = mdl.get("threads", min(os.cpu_count() or 1, 4))
    if isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= 64:
        raise ScenarioError("model.threads", f"must be an integer 1..64, got {threads!r}")
    mjcf = resolve_path(mdl.get("mjcf", "sedan/scene.xml"), base_dir, "model.mjcf", MODELS_DIR)
    ts = number(mdl.get("timestep_s", 0.002), "model.timestep_s", 1e-5, 2e-3)
    wb = dict(SEDAN_WHEELS)
    for k, v in check_keys(mdl.get("wheels"), set(WHEELS) | set(mdl.get("wheels") or {}), "model.wheels").items():
        if k not in WHEELS:
            raise _unknown_wheel("model.wheels", k)
        if not isinstance(v, str):
            raise ScenarioError(f"model.wheels.{k}", "must be a body name")
        wb[k] = v
    car = check_keys(data.get("car"), {"initial_speed_mps", "pre_roll_s", "output_dt_s"}, "car")
    v0 = number(car.get("initial_speed_mps", 27.78), "car.initial_speed_mps", 0.0, 80.0)
    pre = number(car.get("pre_roll_s", 0.3), "car.pre_roll_s", 0.0, 10.0)
    odt = number(car.get("output_dt_s", 0.01), "car.output_dt_s", 1e-4, 1.0)
    stop = check_keys(data.get("stop"), {"speed_mps", "time_s"}, "stop")
    if not stop:
        raise ScenarioError("stop", "give speed_mps and/or time_s")
    sv = number(stop["speed_mps"], "stop.speed_mps", 0.0) if "speed_mps" in stop else None
    st = number(stop["time_s"], "stop.time_s", 0.0, 600.0) if "time_s" in stop else None
    if sv is not None and sv > 0 and sv >= v0:
        raise ScenarioError("stop.speed_mps", f"must be below car.initial_speed_mps = {v0:g}")
    tires = check_keys(data.get("tires"), set(data.get("tires") or {}), "tires")
    for k, v in tires.items():
        if isinstance(v, dict) and k not in _TIRE_TABLES and k not in WHEELS:
            raise _unknown_wheel("tires", k)
    steer = dict(check_keys(data.get("steer"), _STEER_KEYS, "steer"))
    kind = steer.get("kind", "none")
    if kind not in STEER_KINDS:
        raise ScenarioError("steer.kind", f"must be one of {', '.join(STEER_KINDS)}, got {kind!r}")
    _check_number_keys(steer, "steer", ("amplitude_deg", "start_s", "hold_s"))
    _check_number_keys(steer, "steer", ("rise_s", "rate_degps", "frequency_Hz", "dwell_s", "radius_m",
                                        "lookahead_time_s", "min_lookahead_m", "lookahead_m", "gain_radpm",
                                        "preview_s", "margin_m"), 0.0)
    _check_number_keys(steer, "steer", ("understeer_deg_per_g",))
    if kind in ("step", "ramp", "sine_dwell") and "amplitude_deg" not in steer:
        raise ScenarioError("steer.amplitude_deg", f"is required for kind = {kind!r}")
    if kind == "ramp" and "rate_degps" not in steer:
        raise ScenarioError("steer.rate_degps", "is required for kind = 'ramp'")
    if kind == "table" and not ("times_s" in steer and "angles_deg" in steer):
        raise ScenarioError("steer.times_s", "kind = 'table' needs times_s and angles_deg")
    if kind == "path":
        path = steer.get("path", "circle")
        if path not in ("circle", "double_lane_change", "points"):
            raise ScenarioError("steer.path", f"must be 'circle', 'double_lane_change' or 'points', got {path!r}")
        if path == "circle" and "radius_m" not in steer:
            raise ScenarioError("steer.radius_m", "is required for path = 'circle'")
        if steer.get("direction", "left") not in ("left", "right"):
            raise ScenarioError("steer.direction", f"must be 'left' or 'right', got {steer['direction']!r}")
        if path == "points" and "points_xy_m" not in steer:
            raise ScenarioError("steer.points_xy_m", "is required for path = 'points'")
        if steer.get("follower", "pure_pursuit") not in FOLLOWERS:
            raise ScenarioError("steer.follower", f"must be one of {', '.join(FOLLOWERS)}, got {steer['follower']!r}")
    speed = data.get("speed")
    if speed is not None:
        speed = dict(check_keys(speed, _SPEED_KEYS, "speed"))
        _check_number_keys(speed, "speed", _SPEED_KEYS - {"driven", "ramp_mps2"}, 0.0)
        _check_number_keys(speed, "speed", ("ramp_mps2",))
        if speed.get("driven", "front") not in ("front", "rear", "all"):
            raise ScenarioError("speed.driven", f"must be 'front', 'rear' or 'all', got {speed['driven']!r}")
    brake = dict(check_keys(data.get("brake"), _BRAKE_KEYS, "brake"))
    mode = brake.get("mode", "none")
    if mode not in BRAKE_MODES:
        raise ScenarioError("brake.mode", f"must be one of {', '.join(BRAKE_MODES)}, got {mode!r}")
    _check_number_keys(brake, "brake", _BRAKE_KEYS - {"mode"}, 0.0)
    if mode == "pedal" and ("decel_mps2" in brake) == ("torque_Nm" in brake):
        raise ScenarioError("brake.decel_mps2", "mode = 'pedal' needs decel_mps2 or torque_Nm (one of them)")
    if brake.get("front_share", 0.7) > 1.0:
        raise ScenarioError("brake.front_share", f"must be in [0, 1], got {brake['front_share']!r}")
    ab = dict(check_keys(data.get("abs"), _ABS_KEYS | set(data.get("abs") or {}), "abs"))
    if not isinstance(ab.get("rear_select_low", False), bool):
        raise ScenarioError("abs.rear_select_low", f"must be true or false, got {ab['rear_select_low']!r}")
    for k, v in ab.items():
        if k not in _ABS_KEYS and k != "rear_select_low":
            if k not in WHEELS:
                raise _unknown_wheel("abs", k) if isinstance(v, dict) else ScenarioError(
                    f"abs.{k}", f"unknown key (known: {', '.join(sorted(_ABS_KEYS))})")
            check_keys(v, _ABS_KEYS - {"algorithm", "sampling"}, f"abs.{k}")
    thermal = thermal_setup(data)
    tires = data.get("tires") or {}
    for w in WHEELS:
        check_start(thermal, wheel_tire_params(tires, w, base_dir, check_temperature=not thermal.enabled).friction)
    return CarSetup(mjcf, ts, wb, v0, pre, odt, sv, st, steer, speed, brake, ab, threads, thermal)


# -- the car's geometry and state -------------------------------------------

def _yaw(q) -> float:
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def circle_path(radius_m: float, left: bool, start_xy=(0.0, 0.0), n: int = 360) -> np.ndarray:
    """A circle tangent to world +x at start_xy, turning left (centre at +y) or right."""
    sgn = 1.0 if left else -1.0
    phi = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.column_stack([start_xy[0] + radius_m * np.sin(phi), start_xy[1] + sgn * radius_m * (1 - np.cos(phi))])


def dlc_gates(car_width_m: float) -> list[tuple[float, float, float, float]]:
    """ISO 3888-1 double lane change: (x_start, x_end, y_left, y_right) of each lane section, m.

    Sections: 1 (15 m, width 1.1 w + 0.25), 2 (30 m, free), 3 (25 m, w + 1,
    offset 3.5 m to the left of lane 1's left edge... here its right edge is
    lane 1's left edge + 1 m), 4 (25 m, free), 5 (15 m, 1.3 w + 0.25, lane 1
    line at its right edge... aligned right with lane 1), 6 (15 m).  y = 0
    is lane 1's centre line; the course starts at x = DLC_START_M (the car starts near x = 0).
    """
    w1, w3, w5 = 1.1 * car_width_m + 0.25, car_width_m + 1.0, min(1.3 * car_width_m + 0.25, 3.0)
    y1r = -w1 / 2
    y3r = w1 / 2 + 1.0  # lane 3's right edge, 1 m left of lane 1's left edge
    x = DLC_START_M
    return [(x, x + 15.0, w1 / 2, y1r), (x + 45.0, x + 70.0, y3r + w3, y3r), (x + 95.0, x + 110.0, y1r + w5, y1r)]


def dlc_path(car_width_m: float, half_length_m: float = 2.4, margin_m: float = 0.1) -> np.ndarray:
    """A line through the ISO 3888-1 lane sections: the smoothest path (least sum of squared
    curvature, a bounded least-squares problem on a 1 m grid) that keeps the body, half its width
    plus the sweep of half its length at the path's heading, `margin_m` inside every section.

    The sections' centre line is not drivable at the test's 80 km/h: joining the centres with
    cosines over the free 30 m and 25 m needs 9.5 and 13 m/s^2.  This line needs about 4.5
    (`dlc_figures` checks the car's real body against the same sections).
    """
    gates = dlc_gates(car_width_m)
    xs = np.arange(-30.0, 180.0, 1.0)
    n = len(xs)
    end = DLC_START_M + 110.0
    rows = [np.eye(n, k=0)[:-2] - 2 * np.eye(n, k=1)[:-2] + np.eye(n, k=2)[:-2]]
    # Beyond the last section the path leaves straight: penalise its slope too.
    after = np.flatnonzero(xs[:-1] >= end)
    rows.append((np.eye(n, k=1) - np.eye(n))[after])
    A = np.vstack(rows)
    inset = np.full(n, 0.5 * car_width_m + margin_m)
    for _ in range(12):  # the sweep depends on the line's heading: tighten until the line fits its own
        lo, hi = np.full(n, -1e3), np.full(n, 1e3)
        for x0, x1, yl, yr in gates:
            sel = (xs >= x0) & (xs <= x1)
            # Where the sweep would close a section, aim at its middle (and let dlc_figures judge).
            c = np.minimum(inset[sel], 0.5 * (yl - yr) - 1e-3)
            lo[sel], hi[sel] = yr + c, yl - c
        before = xs <= DLC_START_M - 10.0
        lo[before], hi[before] = -1e-6, 1e-6
        y = lsq_linear(A, np.zeros(len(A)), bounds=(lo, hi), method="bvls").x
        need = 0.5 * car_width_m + half_length_m * np.abs(np.sin(np.arctan(np.gradient(y, xs)))) + margin_m
        if np.all(need <= inset + 1e-4):
            break
        inset = np.maximum(inset, need)
    return np.column_stack([xs, y])


class Car:
    """The sedan (any car of four tired wheels) as a vehicle of `run_loop`."""

    def __init__(self, model, data, setup: CarSetup, scenario: dict, base_dir: Path):
        self.model, self.data, self.setup = model, data, setup
        # The data's arrays read every step, kept as views (an MjData attribute costs 0.3 us an access).
        self._ctrl, self._qpos, self._qvel = data.ctrl, data.qpos, data.qvel
        m = model
        self.columns = car_columns(heat=setup.thermal.enabled)
        tires_tbl = scenario.get("tires") or {}
        params = {w: thermal_tire_params(wheel_tire_params(tires_tbl, w, base_dir, not setup.thermal.enabled),
                                         setup.thermal) for w in WHEELS}
        surfaces = scenario_surfaces(scenario, base_dir)
        try:
            self.tires = attach(model, data, [Wheel(setup.wheel_bodies[w], params=params[w], name=w) for w in WHEELS],
                                surfaces=surfaces, threads=setup.threads)
        except TireElementError as exc:
            text = str(exc)
            if text.startswith("surfaces."):
                f, _, problem = text.partition(": ")
                raise ScenarioError(f, problem) from None
            raise ScenarioError("model.wheels" if "body" in text else "model", text) from None
        self.recorded_element = self.tires["fl"]
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1:
            raise ScenarioError("model.mjcf", f"expected one free joint (the car body), found {len(free)}")
        self.qadr, self.vadr = int(m.jnt_qposadr[free[0]]), int(m.jnt_dofadr[free[0]])
        self.body = int(m.jnt_bodyid[free[0]])
        self.ipos = m.body_ipos[self.body].copy()
        self._ipos = tuple(self.ipos.tolist())
        self._state_key, self._state = None, None  # state()'s last answer and what it came from
        self.wall_setup_s = self.wall_abs_target_s = 0.0  # wall time of the start, set by run_car
        self.dt = float(m.opt.timestep)
        # Per wheel: spin dof, brake and motor actuators, steer actuator (front wheels with a steer hinge).
        self.spin_dof, self.brake_act, self.motor_act, self.motor_gear, self.steer_act = {}, {}, {}, {}, {}
        for w in WHEELS:
            el = self.tires[w]
            self.spin_dof[w] = int(m.jnt_dofadr[el.joint_id])
            b = self.tires.brakes[w]
            if b is None:
                raise ScenarioError("model.mjcf", f"wheel {w} ({el.body}) has no mjtire brake actuator")
            self.brake_act[w] = b.actuator_id
            self.motor_act[w] = self.tires.motors[w]
            self.motor_gear[w] = float(m.actuator_gear[self.motor_act[w], 0]) if self.motor_act[w] >= 0 else 1.0
            for j in range(m.njnt):
                if (m.jnt_bodyid[j] == el.body_id and j != el.joint_id and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE):
                    acts = [a for a in joint_actuators(m, j) if not is_brake(m, a) and not is_motor(m, a)]
                    if acts:
                        self.steer_act[w] = (acts[0], j)
        if not self.steer_act and setup.steer.get("kind", "none") != "none":
            raise ScenarioError("steer.kind", "the model has no steering actuator on a wheel's steer hinge")
        # The steering ratio is the actuators' gear (ctrl: the steering-wheel angle); Ackermann's
        # share from the model's custom numeric `mjtire_ackermann` (0: both wheels at the same angle).
        gears = {float(m.actuator_gear[a, 0]) for a, _ in self.steer_act.values()}
        if len(gears) > 1 or (gears and min(gears) <= 0.0):
            raise ScenarioError("model.mjcf", "the steering actuators need one positive gear (the steering ratio), "
                                f"got {sorted(gears)}")
        self.steering_ratio = gears.pop() if gears else 1.0
        self._steer_left = {w: bool(m.body_pos[self.tires[w].body_id][1] > 0.0) for w in self.steer_act}
        self.ackermann = _custom_numeric(m, "mjtire_ackermann", 0.0)
        if not 0.0 <= self.ackermann <= 1.0:
            raise ScenarioError("model.mjcf", f"custom numeric mjtire_ackermann must be in [0, 1], got {self.ackermann:g}")
        # Geometry in the chassis frame.
        pos = {w: np.array(m.body_pos[self.tires[w].body_id]) for w in WHEELS}
        self.wheelbase_m = float(0.5 * (pos["fl"][0] + pos["fr"][0]) - 0.5 * (pos["rl"][0] + pos["rr"][0]))
        self.track_m = float(abs(pos["fl"][1] - pos["fr"][1]))
        self.rear_offset_m = float(self.ipos[0] - 0.5 * (pos["rl"][0] + pos["rr"][0]))  # CG ahead of the rear axle
        self.mass_kg = float(m.body_subtreemass[self.body])
        self.radius_m = float(np.mean([self.tires[w].tire.rolling_radius_m for w in WHEELS]))
        self.n_pre = int(round(setup.pre_roll_s / self.dt))
        self.drive = dict.fromkeys(WHEELS, 0.0)
        self._steer_cmd, self._held, self.brake_t0 = 0.0, None, None
        self._build_drivers()
        # Each wheel's heat (mjtire.thermal_setup): fed from t = 0 on, T0 follows its tread's surface.
        self.heat = {w: make_heat(self.tires[w].tire, setup.thermal) for w in WHEELS}
        self.heat_initial = {w: h.temperatures_C() if h is not None else None for w, h in self.heat.items()}
        self.heat_rows = {w: () for w in WHEELS}  # each wheel's HEAT_COLUMNS as of its ring's last step

    # -- drivers ---------------------------------------------------------------
    def _build_drivers(self) -> None:
        s, st = self.setup, self.setup.steer
        kind = st.get("kind", "none")
        start = float(st.get("start_s", 0.5))
        amp = float(st.get("amplitude_deg", 0.0))
        try:
            if kind == "none":
                self.steer = None
            elif kind == "step":
                self.steer = StepSteer(amp, start, float(st.get("rise_s", 0.15)))
            elif kind == "ramp":
                self.steer = RampSteer(amp, float(st["rate_degps"]), start)
            elif kind == "sine_dwell":
                self.steer = SineDwellSteer(amp, float(st.get("frequency_Hz", 0.7)), float(st.get("dwell_s", 0.5)), start)
            elif kind == "table":
                self.steer = TableSteer(st["times_s"], st["angles_deg"])
            else:
                self.steer = self._path_follower(st)
        except DriverError as exc:
            raise ScenarioError("steer", str(exc)) from None
        except (TypeError, ValueError) as exc:
            raise ScenarioError("steer", str(exc)) from None
        self.hold_s = float(st["hold_s"]) if "hold_s" in st else None
        sp = s.speed
        self.speed = None
        if sp is not None:
            self.speed = SpeedController(float(sp.get("target_mps", s.initial_speed_mps)), self.mass_kg, self.radius_m,
                                         kp_per_s=float(sp.get("kp_per_s", 2.0)), ki_per_s2=float(sp.get("ki_per_s2", 0.5)),
                                         max_torque_Nm=float(sp.get("max_torque_Nm", 6000.0)),
                                         ramp_mps2=float(sp.get("ramp_mps2", 0.0)),
                                         ramp_start_s=float(sp.get("ramp_start_s", 0.0)),
                                         max_target_mps=float(sp.get("max_target_mps", math.inf)))
            driven = sp.get("driven", "front")
            self.driven = {"front": ("fl", "fr"), "rear": ("rl", "rr"), "all": WHEELS}[driven]
            missing = [w for w in self.driven if self.motor_act[w] < 0]
            if missing:
                raise ScenarioError("speed.driven", f"wheels {', '.join(missing)} have no drive motor")
            self.speed_until = float(sp.get("until_s", math.inf))
        b = s.brake
        self.brake_mode = b.get("mode", "none")
        self.brake_start = float(b.get("start_s", 0.0))
        self.pedal = None
        if self.brake_mode == "pedal":
            self.pedal = BrakePedal(self.mass_kg, self.radius_m, decel_mps2=b.get("decel_mps2"), torque_Nm=b.get("torque_Nm"),
                                    front_share=float(b.get("front_share", 0.7)), start_s=self.brake_start,
                                    rise_s=float(b.get("rise_s", 0.1)))
        self.lock_torque = float(b.get("lock_torque_Nm", 2.0e4))
        self.abs = {}
        self.select_low = False
        if self.brake_mode == "abs":
            base = {k: v for k, v in s.abs.items() if k not in WHEELS and k != "rear_select_low"}
            for w in WHEELS:
                tbl = {**base, **(s.abs.get(w) or {})}
                try:
                    self.abs[w] = make_controller(tbl, self.dt, self.tires[w].tire.rolling_radius_m)
                except ScenarioError as exc:
                    raise ScenarioError(exc.field if w not in s.abs else exc.field.replace("abs", f"abs.{w}", 1),
                                        exc.problem) from None
            self.abs_min_speed = float(base.get("min_speed_mps", 0.0))
        self.select_low = bool(s.abs.get("rear_select_low", False))

    def _path_follower(self, st: dict) -> PurePursuit | FeedforwardFollower:
        path = st.get("path", "circle")
        if path == "circle":
            r = float(st["radius_m"])
            delta_max = min(float(self.model.jnt_range[j, 1]) for _, j in self.steer_act.values())
            r_min = self.wheelbase_m / math.tan(delta_max) + 0.5 * self.track_m
            if r < r_min:
                raise ScenarioError("steer.radius_m", f"{r:g} m is below the car's turning radius {r_min:.2f} m "
                                    f"(wheelbase {self.wheelbase_m:.2f} m, steer limit {math.degrees(delta_max):.1f} deg)")
            pts, closed = circle_path(r, st.get("direction", "left") == "left"), True
        elif path == "double_lane_change":
            pts, closed = dlc_path(self.car_width_m, margin_m=float(st.get("margin_m", 0.1))), False
        else:
            pts, closed = np.asarray(st["points_xy_m"], dtype=float), False
        if st.get("follower", "pure_pursuit") == "feedforward":
            return FeedforwardFollower(pts, self.wheelbase_m, float(st.get("understeer_deg_per_g", 2.5)),
                                       float(st.get("gain_radpm", 0.053)), float(st.get("lookahead_m", 14.2)),
                                       float(st.get("preview_s", 0.1)), closed=closed)
        return PurePursuit(pts, self.wheelbase_m, self.rear_offset_m, float(st.get("lookahead_time_s", 0.6)),
                           float(st.get("min_lookahead_m", 4.0)), closed=closed)

    @property
    def car_width_m(self) -> float:
        return self.track_m + 0.205  # the outer tire walls

    # -- state -----------------------------------------------------------------
    def state(self) -> tuple[CarState, tuple[float, float, float]]:
        """The CG's state and world velocity (m/s), from the free joint's qpos and qvel.  The
        loop asks for it three times a step at one state (control, the stop test, the row):
        computed once per distinct (qpos, qvel) of the free joint."""
        key = (*self._qpos[self.qadr:self.qadr + 7].tolist(), *self._qvel[self.vadr:self.vadr + 6].tolist())
        if key != self._state_key:
            self._state = self._compute_state(key)
            self._state_key = key
        return self._state

    def _compute_state(self, key: tuple) -> tuple[CarState, tuple]:
        """From the free joint's (x, y, z, quaternion w x y z, v_world, omega_body); in Python
        floats: about 10 us in the car's loop, against 100 us with numpy on 3-vectors."""
        x0, y0, _, q0, q1, q2, q3, vx, vy, vz, wbx, wby, wbz = key
        # The body's rotation R(q), as mju_quat2Mat (a unit quaternion).
        q00, q11, q22, q33 = q0 * q0, q1 * q1, q2 * q2, q3 * q3
        q01, q02, q03, q12, q13, q23 = q0 * q1, q0 * q2, q0 * q3, q1 * q2, q1 * q3, q2 * q3
        R = ((q00 + q11 - q22 - q33, 2.0 * (q12 - q03), 2.0 * (q13 + q02)),
             (2.0 * (q12 + q03), q00 - q11 + q22 - q33, 2.0 * (q23 - q01)),
             (2.0 * (q13 - q02), 2.0 * (q23 + q01), q00 - q11 - q22 + q33))
        px, py, pz = self._ipos
        rx, ry, rz = (a * px + b * py + c * pz for a, b, c in R)  # the CG from the body's origin, world
        wx, wy, wz = (a * wbx + b * wby + c * wbz for a, b, c in R)
        v = (vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx)
        yaw = _yaw((q0, q1, q2, q3))
        c, s = math.cos(yaw), math.sin(yaw)
        st = CarState(x0 + rx, y0 + ry, yaw, c * v[0] + s * v[1], -s * v[0] + c * v[1], wz)
        return st, v

    def installed(self):
        return self.tires.installed()

    def initial_state(self) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "standing")
        if key >= 0:
            mujoco.mj_resetDataKeyframe(m, d, key)
        # Static loads: the car at rest in the static equilibrium of its weight on the tires' radial
        # springs (`static_or_after`: its height, roll, pitch and suspension); where that is not
        # found from the keyframe (a wheel in the air, say), after 0.3 s at rest on the brakes.
        # Then the clock goes back to -pre_roll_s and the tires and brakes start afresh.
        mujoco.mj_forward(m, d)

        def on_the_brakes():
            with self.tires.installed():
                self.tires.set_brake(500.0)
                while d.time < 0.3 - 1e-9:
                    mujoco.mj_step(m, d)
            d.time = 0.0

        static_or_after(m, d, [self.tires[w] for w in WHEELS], on_the_brakes)
        self.static_loads_N = {w: float(self.tires[w].normal_load_N(d)) for w in WHEELS}
        # target_slip = "auto": each wheel's s* at its static load (one sweep per distinct tire and
        # load, those concurrently on the car's threads; cached, mjtire.slip_target).
        self.auto_target_slip = {}
        t_target = time.perf_counter()
        auto = [w for w, c in self.abs.items() if getattr(c, "target_slip", 0.0) is None]
        if auto:
            found = optimum_slips([(self.tires[w].tire.params, self.static_loads_N[w]) for w in auto],
                                  max(self.setup.initial_speed_mps, 1.0), threads=self.setup.threads)
            for w, s in zip(auto, found):
                self.abs[w].set_target(s)
                self.auto_target_slip[w] = s
        self.wall_abs_target_s = time.perf_counter() - t_target
        com = d.subtree_com[self.body]
        road_z = float(np.mean([self.tires[w].kinematics().contact_m[2] for w in WHEELS]))
        self.cg_height_m = float(com[2] - road_z)
        self.yaw_inertia = self._yaw_inertia()
        d.ctrl[:] = 0.0
        d.qvel[:] = 0.0
        d.qvel[self.vadr] = self.setup.initial_speed_mps
        d.time = -self.setup.pre_roll_s
        self.tires.match_spin()
        self.tires.reset()

    def _yaw_inertia(self) -> float:
        m, d = self.model, self.data
        com = d.subtree_com[self.body]
        total = 0.0
        for b in range(m.nbody):
            p, ok = b, False
            while p > 0:
                if p == self.body:
                    ok = True
                    break
                p = int(m.body_parentid[p])
            if not ok:
                continue
            R = d.ximat[b].reshape(3, 3)
            Izz = float((R @ np.diag(m.body_inertia[b]) @ R.T)[2, 2])
            dx, dy = d.xipos[b][0] - com[0], d.xipos[b][1] - com[1]
            total += Izz + float(m.body_mass[b]) * (dx * dx + dy * dy)
        return total

    # -- the loop's calls -----------------------------------------------------
    def pre_step(self) -> None:
        self.control(None)

    def start(self) -> None:
        st, v = self.state()
        self.x0, self.y0, self.v0 = st.x_m, st.y_m, st.speed_mps
        self._v_acc_prev, self._t_acc_prev = np.array(v), 0.0
        self._steer_cmd = 0.0
        self._held = None
        self._abs_hold: dict[str, float] = {}
        self.brake_x0 = self.brake_t0 = self.brake_v0 = None
        for c in self.abs.values():
            c.reset()
        if self.steer is not None:
            self.steer.reset()
        self.drive = dict.fromkeys(WHEELS, 0.0)
        self.tire_work0 = {}
        for w in WHEELS:
            tire = self.tires[w].tire
            self.tire_work0[w] = (tire.energy.friction_J, tire.energy.body_damping_J)
            if self.heat[w] is not None:
                self.heat[w].start(tire)
                self.heat_rows[w] = heat_columns(self.heat[w])

    def control(self, t: float | None) -> None:
        ctrl = self._ctrl
        st, _ = self.state()
        braking = t is not None and self.brake_mode != "none" and t >= self.brake_start
        if braking and self.brake_t0 is None:
            self.brake_t0, self.brake_x0, self.brake_y0, self.brake_v0 = t, st.x_m, st.y_m, st.speed_mps
        # Steer (held at zero during the pre-roll).
        delta = 0.0
        if self.steer is not None and t is not None:
            if self.hold_s is not None and t >= self.hold_s:
                delta = self._steer_cmd if self._held is None else self._held
                self._held = delta
            else:
                delta = self.steer.update(t, st)
        elif self.steer is not None and isinstance(self.steer, (PurePursuit, FeedforwardFollower)):
            delta = self.steer.update(0.0, st)
        self._steer_cmd = delta
        left, right = ackermann_steer(delta, self.wheelbase_m, self.track_m, self.ackermann)
        for w, (a, _) in self.steer_act.items():
            ctrl[a] = self.steering_ratio * (left if self._steer_left[w] else right)
        # Drive.
        total = 0.0
        if self.speed is not None and not braking and (t is None or t < self.speed_until):
            total = self.speed.update(0.0 if t is None else t, st)
        for w in WHEELS:
            self.drive[w] = total / len(self.driven) if (self.speed is not None and w in self.driven) else 0.0
            if self.motor_act[w] >= 0:
                ctrl[self.motor_act[w]] = self.drive[w] / self.motor_gear[w]
        # Brakes.
        torque = dict.fromkeys(WHEELS, 0.0)
        if braking:
            for w in WHEELS:
                if self.brake_mode == "lock":
                    torque[w] = self.lock_torque
                elif self.brake_mode == "pedal":
                    cmd = self.pedal.update(t)
                    torque[w] = cmd.front_Nm if w[0] == "f" else cmd.rear_Nm
                else:
                    torque[w] = self._abs_torque(w, t - self.brake_t0)
            if self.brake_mode == "abs" and self.select_low:
                # Production ABS's select-low rear axle: both rear wheels get the lower torque (stability on mu-split).
                torque["rl"] = torque["rr"] = min(torque["rl"], torque["rr"])
        for w in WHEELS:
            ctrl[self.brake_act[w]] = torque[w]

    def _abs_torque(self, w: str, t: float) -> float:
        c = self.abs[w]
        meas, v_c = abs_measurement(self.tires[w], float(self._qvel[self.spin_dof[w]]), c)
        if self.abs_min_speed > 0.0 and v_c < self.abs_min_speed:
            if w not in self._abs_hold:
                self._abs_hold[w] = float(self.setup.abs.get("hold_torque_Nm", c.torque_Nm))
            return self._abs_hold[w]
        return c.update(t, meas)

    def after_step(self) -> None:
        for w, h in self.heat.items():
            if h is not None and h.after_advance(self.tires[w].tire, self.dt):
                self.heat_rows[w] = heat_columns(h)  # they change only at the ring's steps

    def speed_mps(self) -> float:
        """The CG's speed over the ground (a car sliding sideways is not at rest)."""
        st, _ = self.state()
        return st.speed_mps

    def row(self, t_now: float) -> tuple:
        st, v = self.state()
        v = np.array(v)
        dt_out = max(t_now - self._t_acc_prev, self.dt)
        a = (v - self._v_acc_prev) / dt_out
        self._v_acc_prev, self._t_acc_prev = v, t_now
        c, s = math.cos(st.yaw_rad), math.sin(st.yaw_rad)
        ax, ay = float(c * a[0] + s * a[1]), float(-s * a[0] + c * a[1])
        out = [t_now, st.x_m, st.y_m, st.yaw_rad, st.speed_mps, st.vx_mps, st.vy_mps, st.yaw_rate_radps, ax, ay,
               math.degrees(math.atan2(st.vy_mps, st.vx_mps)) if st.speed_mps > 0.1 else 0.0,
               math.degrees(self._steer_cmd)]
        for w in WHEELS:
            f, sl = self.tires[w].force, self.tires[w].slip
            b = self.tires.brakes[w]
            out += [sl.slip_ratio, math.degrees(sl.slip_angle_rad), f.fx_N, f.fy_N, f.fz_N, f.mz_Nm, b.torque_Nm,
                    self.drive[w], float(self._qvel[self.spin_dof[w]])]
        for w in WHEELS:
            out += self.heat_rows[w]
        return tuple(float(x) for x in out)

    def summary(self, arr: np.ndarray, info: dict, wall: float, scenario: dict) -> dict[str, Any]:
        col = {n: arr[:, i] for i, n in enumerate(self.columns)}
        st, _ = self.state()
        t_end = float(self.data.time - info["t0"])
        out: dict[str, Any] = {"stop_reason": info["stop_reason"], "v0_mps": self.v0, "v1_mps": st.speed_mps}
        if self.brake_t0 is not None:
            t_b = t_end - self.brake_t0
            out["stop_time_s"] = t_b
            out["stop_distance_m"] = float(math.hypot(st.x_m - self.brake_x0, st.y_m - self.brake_y0))
            out["mean_decel_mps2"] = (self.brake_v0 - st.speed_mps) / t_b if t_b > 0 else 0.0
            out["brake_start_speed_mps"] = self.brake_v0
        else:
            out["stop_time_s"] = out["stop_distance_m"] = out["mean_decel_mps2"] = None
        # While moving: at rest a held brake rings and the differenced a_y means nothing.
        moving = col["v_mps"] > 2.0
        out["max_lateral_accel_mps2"] = float(np.max(np.abs(col["ay_mps2"][moving]))) if np.any(moving) else 0.0
        late = col["t_s"] >= t_end - 0.5
        out["yaw_rate_steady_radps"] = float(np.mean(col["yaw_rate_radps"][late])) if np.any(late) else 0.0
        out["maneuver"] = maneuver_figures(self, col, scenario)
        sim = float(self.setup.pre_roll_s + t_end)
        # The one-off start (model, tires, kernels compiled or loaded, static loads, ABS targets) apart
        # from the stepping (pre-roll and run), whose real-time factor is what a longer run approaches.
        setup_s = getattr(self, "wall_setup_s", 0.0)
        stepping = wall - setup_s
        out.update({"sim_time_s": sim, "wall_time_s": wall, "real_time_factor": sim / wall if wall > 0 else None,
                    "wall_setup_s": setup_s, "wall_abs_target_s": self.wall_abs_target_s, "wall_stepping_s": stepping,
                    "stepping_real_time_factor": sim / stepping if stepping > 0 else None,
                    "physics_steps": info["steps"], "timestep_s": self.dt})
        out["car"] = {"mass_kg": self.mass_kg, "wheelbase_m": self.wheelbase_m, "track_m": self.track_m,
                      "cg_height_m": self.cg_height_m, "yaw_inertia_kgm2": self.yaw_inertia,
                      "cg_to_front_axle_m": self.wheelbase_m - self.rear_offset_m,
                      "steering_ratio": self.steering_ratio, "ackermann": self.ackermann,
                      "static_wheel_loads_N": self.static_loads_N,
                      **({"abs_target_slip": self.auto_target_slip} if self.auto_target_slip else {}),
                      "front_axle_share": (self.static_loads_N["fl"] + self.static_loads_N["fr"])
                      / sum(self.static_loads_N.values())}
        for w, h in self.heat.items():
            if h is not None:
                h.flush(self.tires[w].tire)
        out["thermal"] = {w: heat_summary(self.heat[w], self.heat_initial[w], self.tires[w].tire, self.tire_work0[w])
                          for w in WHEELS}
        out["scenario"] = {**scenario, "model": {**(scenario.get("model") or {}), "mjcf": str(self.setup.mjcf)}}
        return out


# -- maneuver figures ----------------------------------------------------------

def _first_crossing(t: np.ndarray, y: np.ndarray, level: float, after: float) -> float | None:
    idx = np.nonzero((t >= after) & (np.abs(y) >= abs(level)))[0]
    if not len(idx):
        return None
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    y0, y1 = abs(y[i - 1]), abs(y[i])
    return float(t[i - 1] + (t[i] - t[i - 1]) * (abs(level) - y0) / (y1 - y0)) if y1 != y0 else float(t[i])


def step_steer_figures(t, r, t50: float, steady_from: float) -> dict:
    """ISO 7401: steady yaw rate (mean after steady_from), response time (50 % steer to 90 % of
    steady), peak response time (50 % steer to the yaw-rate peak), overshoot (peak / steady - 1)."""
    after = t >= t50
    k = int(np.argmax(np.abs(r) * after))
    late = t >= steady_from
    if not np.any(late):  # the run ended before the yaw rate could settle
        return {"yaw_rate_steady_radps": None, "yaw_rate_response_time_s": None,
                "peak_response_time_s": float(t[k] - t50), "yaw_rate_peak_radps": float(r[k]), "overshoot": None}
    steady = float(np.mean(r[late]))
    t90 = _first_crossing(t, r, 0.9 * steady, t50)
    return {"yaw_rate_steady_radps": steady, "yaw_rate_response_time_s": None if t90 is None else t90 - t50,
            "peak_response_time_s": float(t[k] - t50), "yaw_rate_peak_radps": float(r[k]),
            "overshoot": float(r[k] / steady - 1.0) if steady != 0 else None}


def maneuver_figures(car: Car, col: dict, scenario: dict) -> dict:
    """The figures of the maneuver the scenario runs (by its steer kind and brake mode)."""
    t, r = col["t_s"], col["yaw_rate_radps"]
    out: dict[str, Any] = {"yaw_angle_end_deg": float(math.degrees(col["yaw_rad"][-1])) if len(t) else 0.0,
                           "lateral_deviation_end_m": float(col["y_m"][-1] - car.y0) if len(t) else 0.0,
                           "max_sideslip_deg": float(np.max(np.abs(col["sideslip_deg"]))) if len(t) else 0.0}
    steer = car.steer
    if isinstance(steer, StepSteer) and len(t):
        out.update(step_steer_figures(t, r, steer.half_steer_s, max(t[-1] - 1.0, steer.half_steer_s + 1.0)))
        late = t >= t[-1] - 1.0
        out["lateral_accel_steady_mps2"] = float(np.mean(col["ay_mps2"][late]))
    if isinstance(steer, SineDwellSteer) and len(t):
        cos = steer.end_of_steer_s
        # FMVSS 126 S5.2: the peak is the first local yaw-rate peak after the steer changes sign.
        sign_change = steer.start_s + 0.5 / steer.frequency_Hz
        lobe = (t >= sign_change) & (t <= cos + 0.5)
        sgn = -math.copysign(1.0, steer.amplitude_rad)
        k = int(np.argmax(sgn * r * lobe))
        peak = float(r[k])
        out.update({"end_of_steer_s": cos, "yaw_rate_peak_radps": peak,
                    "yaw_rate_ratio_1_00s": float(np.interp(cos + 1.0, t, r) / peak),
                    "yaw_rate_ratio_1_75s": float(np.interp(cos + 1.75, t, r) / peak),
                    "lateral_displacement_1_07s_m": float(np.interp(steer.start_s + 1.07, t, _lateral(car, col)))})
        # The standard's lateral stability (yaw rate ratios) and responsiveness (lateral displacement;
        # it applies from 5 times the steer angle of 0.3 g, which the scenario's amplitude sets).
        out["fmvss126_stable"] = bool(abs(out["yaw_rate_ratio_1_00s"]) <= 0.35 and abs(out["yaw_rate_ratio_1_75s"]) <= 0.20)
        out["fmvss126_responsive"] = bool(abs(out["lateral_displacement_1_07s_m"]) >= 1.83)
        out["passes_fmvss126"] = out["fmvss126_stable"] and out["fmvss126_responsive"]
    st = car.setup.steer
    if st.get("kind") == "path" and st.get("path", "circle") == "circle" and car.hold_s is None and len(t):
        out.update(circle_figures(col, float(st["radius_m"]), car))
    if st.get("kind") == "path" and st.get("path") == "double_lane_change" and len(t):
        out.update(dlc_figures(col, car))
    if car.brake_t0 is not None and car.hold_s is not None and len(t):
        tb = car.brake_t0
        r0 = float(np.interp(tb, t, r))
        out.update({"brake_in_turn_yaw_rate_at_brake_radps": r0,
                    "yaw_rate_ratio_1s_after_brake": float(np.interp(tb + 1.0, t, r) / r0) if r0 else None,
                    "sideslip_change_1s_deg": float(np.interp(tb + 1.0, t, col["sideslip_deg"])
                                                    - np.interp(tb, t, col["sideslip_deg"])),
                    "lateral_accel_at_brake_mps2": float(np.interp(tb, t, col["ay_mps2"]))})
        if st.get("kind") == "path" and st.get("path", "circle") == "circle":
            # The distance from the circle (circle_path: tangent to +x at the origin), > 0 outside it.
            R = float(st["radius_m"])
            cy = R if st.get("direction", "left") == "left" else -R
            off = np.hypot(col["x_m"], col["y_m"] - cy) - R
            out["path_deviation_at_brake_m"] = float(np.interp(tb, t, off))
            out["path_deviation_1s_after_brake_m"] = float(np.interp(tb + 1.0, t, off))
    return out


def _lateral(car: Car, col: dict) -> np.ndarray:
    """Lateral displacement of the CG from its straight-ahead line at t = 0 (m, > 0 left)."""
    return col["y_m"] - car.y0


def circle_figures(col: dict, radius_m: float, car: Car) -> dict:
    """ISO 4138 constant radius: understeer gradient dδ/da_y (deg/g) fitted in the linear range
    (1 < a_y < 4 m/s^2), the Ackermann angle l/R, and the highest steady a_y."""
    ay, delta, t = col["ay_mps2"], col["steer_deg"], col["t_s"]
    vx, r = col["vx_mps"], col["yaw_rate_radps"]
    # Quasi-steady a_y = v r (less noisy than the differenced a_y); the standard allows either.
    ay_q = vx * r
    sgn = math.copysign(1.0, float(np.mean(ay_q[len(ay_q) // 2:]))) if len(ay_q) else 1.0
    settle = t > t[0] + 3.0
    lin = settle & (sgn * ay_q > 1.0) & (sgn * ay_q < 4.0)
    out: dict[str, Any] = {"ackermann_deg": math.degrees(car.wheelbase_m / radius_m)}
    if np.count_nonzero(lin) > 10:
        k, c0 = np.polyfit(sgn * ay_q[lin] / G, sgn * delta[lin], 1)
        out["understeer_gradient_deg_per_g"] = float(k)
        out["steer_at_zero_ay_deg"] = float(c0)
        ay_lin = ay[lin]
        out["ay_check_rel"] = float(np.mean(np.abs(ay_lin)) / np.mean(np.abs(ay_q[lin])) - 1.0)
    else:
        out["understeer_gradient_deg_per_g"] = None
    # The highest a_y held for 1 s (a mean over a sliding 1 s window).
    n = max(int(round(1.0 / max(t[1] - t[0], 1e-6))), 1) if len(t) > 1 else 1
    if len(ay_q) >= n:
        mean = np.convolve(sgn * ay_q, np.ones(n) / n, mode="valid")
        out["max_lateral_accel_steady_mps2"] = float(np.max(mean))
    return out


def dlc_figures(col: dict, car: Car) -> dict:
    """ISO 3888-1: passed when the car's body (the CG's track +- half the car width, with its
    yaw) stays inside every lane section; max |a_y| and sideslip within the course."""
    x, y, yaw = col["x_m"], col["y_m"], col["yaw_rad"]
    half_w, half_l = 0.5 * car.car_width_m, 2.4
    passed, worst = True, math.inf
    for x0, x1, yl, yr in dlc_gates(car.car_width_m):
        sel = (x >= x0) & (x <= x1)
        if not np.any(sel):
            passed = False
            continue
        # The body's corners' lateral extent: half width plus the yaw's sweep of half the length.
        ext = half_w * np.abs(np.cos(yaw[sel])) + half_l * np.abs(np.sin(yaw[sel]))
        margin = np.minimum(yl - (y[sel] + ext), (y[sel] - ext) - yr)
        worst = min(worst, float(np.min(margin)))
        passed = passed and bool(np.all(margin >= 0))
    course = (x >= DLC_START_M) & (x <= DLC_START_M + 125.0)
    return {"dlc_passed": passed, "dlc_min_margin_m": worst,
            "dlc_max_lateral_accel_mps2": float(np.max(np.abs(col["ay_mps2"][course]))) if np.any(course) else None,
            "dlc_max_sideslip_deg": float(np.max(np.abs(col["sideslip_deg"][course]))) if np.any(course) else None,
            "dlc_exit_speed_mps": (float(np.interp(DLC_START_M + 125.0, x, col["v_mps"]))
                                   if x[-1] >= DLC_START_M + 125.0 else None)}


# -- the run -----------------------------------------------------------------

def run_car(scenario: dict[str, Any], base_dir: Path, recorder=None, progress=None, checkpoint=None) -> VehicleResult:
    """Run a kind = "car" scenario; returns a VehicleResult with `car_columns()`."""
    setup = resolve_car(scenario, base_dir)
    wall0 = time.perf_counter()
    model, data = load_model(setup.mjcf, setup.timestep_s)
    car = Car(model, data, setup, scenario, base_dir)
    car.initial_state()
    car.wall_setup_s = time.perf_counter() - wall0
    est = setup.stop_time_s if setup.stop_time_s is not None else setup.initial_speed_mps / (0.8 * G) + 1.0
    if recorder is not None and hasattr(recorder, "bind"):
        recorder.bind(car)  # a CarRecorder logs the car's bodies and four tires
    arr, info = run_loop(model, data, car, setup.stop_speed_mps, setup.stop_time_s, setup.output_dt_s, est, recorder,
                         progress, None if checkpoint is None else (lambda rows: checkpoint(car.columns, rows)))
    summary = car.summary(arr, info, time.perf_counter() - wall0, scenario)
    return VehicleResult(car.columns, arr, summary, None)
