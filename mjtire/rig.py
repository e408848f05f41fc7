"""A tire test rig: drive any Tire with prescribed kinematics, no MuJoCo.

Like Chrono's ChTireTestRig: the inputs are functions of time (car speed
v_c, longitudinal slip s or spin omega, slip angle theta, normal load F_N),
and `run` steps in a fixed order: kinematics -> synchronize -> advance ->
record.  `steady_state` runs until the forces settle and returns their
mean; `ramped_point` reaches a point from a defined start (`free_rolling`)
by a linear ramp (`Ramp`) and then holds it, as a rig does, so that its
result depends on the point alone (sweeps use it).

Settling criterion (documented contract): the forces are averaged over
consecutive windows of `window_s` (default: three periods of the tire's
lowest rotational mode, 83 ms for the default tire, so that the belt-rim
oscillation, which velocity-weakening friction can sustain past the
mu-slip peak, does not bias a window); the point has
settled when, after at least `min_time_s`, two consecutive window means of
mu_x and mu_y differ by less than `tol` and Mz by less than tol * F_N *
0.01 m.  The result is the mean over the last two windows.  If `max_time_s`
passes first, the point is returned with settled = False and the mean over
the later half of its windows (past the mu-slip peak velocity-weakening
friction can sustain the belt-rim oscillation; a longer mean is steadier).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from .tire import Tire, WheelState

Schedule = Callable[[float], float] | float


def _fn(x: Schedule) -> Callable[[float], float]:
    return x if callable(x) else (lambda t, v=float(x): v)


def wheel_state(speed_mps: float, slip: float, slip_angle_rad: float, load_N: float, radius_m: float,
                camber_rad: float = 0.0, turn_slip_per_m: float = 0.0) -> WheelState:
    """Wheel kinematics for car speed v_c, slip s and slip angle theta.

    v_x = v_c cos theta, v_y = v_c sin theta, v_R = (1 - s) v_x.  A camber
    gamma (> 0 leaning left) and a turn slip phi_t (1/m: the yaw rate over
    v_c, > 0 turning left, the path's curvature) give the spin about the
    road normal psi' - Omega sin gamma = phi_t v_c - Omega sin gamma
    (MODEL.md section 9).
    """
    vx = speed_mps * math.cos(slip_angle_rad)
    vy = speed_mps * math.sin(slip_angle_rad)
    omega = (1.0 - slip) * vx / radius_m
    if camber_rad == 0.0 and turn_slip_per_m == 0.0:
        return WheelState(vx, vy, omega, load_N)
    spin = turn_slip_per_m * speed_mps - omega * math.sin(camber_rad)
    return WheelState(vx, vy, omega, load_N, spin_radps=spin, camber_rad=camber_rad)


@dataclass
class RigResult:
    """Time series recorded by `TireTestRig.run` (one row per output step)."""

    t_s: np.ndarray
    v_c_mps: np.ndarray
    v_R_mps: np.ndarray
    slip: np.ndarray
    slip_angle_rad: np.ndarray
    fx_N: np.ndarray
    fy_N: np.ndarray
    fz_N: np.ndarray
    mz_Nm: np.ndarray
    road_fx_N: np.ndarray
    road_fy_N: np.ndarray

    @property
    def mu_x(self) -> np.ndarray:
        return np.where(self.fz_N > 0, -self.fx_N / np.maximum(self.fz_N, 1e-12), 0.0)

    @property
    def mu_y(self) -> np.ndarray:
        return np.where(self.fz_N > 0, -self.fy_N / np.maximum(self.fz_N, 1e-12), 0.0)


class TireTestRig:
    """Drives a Tire: speed(t) [m/s], slip(t) or omega(t), slip_angle(t) [rad], normal_load(t) [N],
    camber(t) [rad, > 0 leaning left] and yaw_rate(t) [rad/s, > 0 turning left] (the spin about
    the road normal is yaw_rate - omega sin camber; a steered wheel at standstill: yaw_rate alone)."""

    def __init__(self, tire: Tire, speed: Schedule, normal_load: Schedule, slip: Schedule | None = 0.0,
                 slip_angle: Schedule = 0.0, omega: Schedule | None = None, camber: Schedule = 0.0,
                 yaw_rate: Schedule = 0.0):
        if (slip is None) == (omega is None):
            raise ValueError("give exactly one of slip and omega")
        self.tire = tire
        self.speed, self.load, self.angle = _fn(speed), _fn(normal_load), _fn(slip_angle)
        self.slip = _fn(slip) if slip is not None else None
        self.omega = _fn(omega) if omega is not None else None
        self.camber, self.yaw_rate = _fn(camber), _fn(yaw_rate)

    def wheel_at(self, t: float) -> WheelState:
        R = self.tire.rolling_radius_m
        th = self.angle(t)
        v = self.speed(t)
        omega = (1.0 - self.slip(t)) * (v * math.cos(th)) / R if self.slip is not None else self.omega(t)
        gamma, yaw = self.camber(t), self.yaw_rate(t)
        spin = yaw - omega * math.sin(gamma) if (gamma != 0.0 or yaw != 0.0) else 0.0
        if self.slip is not None and spin == 0.0 and gamma == 0.0:
            return wheel_state(v, self.slip(t), th, self.load(t), R)
        return WheelState(v * math.cos(th), v * math.sin(th), omega, self.load(t), spin_radps=spin, camber_rad=gamma)

    def run(self, t_end: float, dt_out: float = 1e-3, callback: Callable[[Tire], None] | None = None) -> RigResult:
        """Advance from the tire's time to t_end, recording every dt_out (s).

        Kinematics are sampled at the middle of each output step.
        `callback(tire)` runs after each step; raising StopIteration ends the run.
        """
        tire = self.tire
        n = max(int(round((t_end - tire.t) / dt_out)), 0)
        rows = np.zeros((n, 11))
        k = 0
        for k in range(n):
            t_mid = tire.t + 0.5 * dt_out
            tire.synchronize(tire.t, self.wheel_at(t_mid))
            f = tire.advance(dt_out)
            s = tire.slip
            rows[k] = (tire.t, s.v_c_mps, s.v_R_mps, s.slip_ratio, s.slip_angle_rad, f.fx_N, f.fy_N, f.fz_N,
                       f.mz_Nm, f.road_fx_N, f.road_fy_N)
            if callback is not None:
                try:
                    callback(tire)
                except StopIteration:
                    k += 1
                    break
        else:
            k = n
        return RigResult(*rows[:k].T.copy())


@dataclass(frozen=True)
class SteadyPoint:
    """Mean forces of a settled operating point (wheel frame, tire on rim)."""

    speed_mps: float
    slip: float
    slip_angle_rad: float
    load_N: float
    fx_N: float
    fy_N: float
    mz_Nm: float
    fz_N: float
    settled: bool
    time_s: float
    max_body_displacement_m: float

    @property
    def mu_x(self) -> float:
        return -self.fx_N / self.fz_N

    @property
    def mu_y(self) -> float:
        return -self.fy_N / self.fz_N


@dataclass(frozen=True)
class SettleCriterion:
    window_s: float | None = None
    min_time_s: float = 0.1
    max_time_s: float = 1.0
    tol: float = 2e-3


def steady_state(tire: Tire, speed_mps: float, slip: float = 0.0, slip_angle_rad: float = 0.0,
                 load_N: float = 2000.0, criterion: SettleCriterion = SettleCriterion(),
                 fresh: bool = False, dt_out: float = 1e-3, camber_rad: float = 0.0,
                 turn_slip_per_m: float = 0.0) -> SteadyPoint:
    """Run the tire at constant kinematics until the forces settle (module doc);
    camber and turn slip as in `wheel_state`."""
    if fresh:
        tire.reset()
    wheel = wheel_state(speed_mps, slip, slip_angle_rad, load_N, tire.rolling_radius_m, camber_rad, turn_slip_per_m)
    tire.synchronize(tire.t, wheel)
    window = criterion.window_s or 3.0 / tire.rotational_mode.frequency_Hz
    per_window = max(int(round(window / dt_out)), 1)
    means: list[tuple[float, float, float]] = []
    t0 = tire.t
    settled = False
    mz_tol = criterion.tol * max(load_N, 1.0) * 0.01
    while True:
        acc = np.zeros(3)
        for _ in range(per_window):
            f = tire.advance(dt_out)
            acc += (f.fx_N, f.fy_N, f.mz_Nm)
        means.append(tuple(acc / per_window))
        elapsed = tire.t - t0
        if len(means) >= 2 and elapsed >= criterion.min_time_s:
            (ax, ay, am), (bx, by, bm) = means[-2], means[-1]
            if abs(ax - bx) < criterion.tol * load_N and abs(ay - by) < criterion.tol * load_N and abs(am - bm) < mz_tol:
                settled = True
                break
        if elapsed >= criterion.max_time_s:
            break
    # Settled: the last two windows.  Not settled (a sustained oscillation):
    # the later half of the run, the best estimate of the cycle's mean.
    last = np.mean(means[-2:] if settled else means[len(means) // 2:], axis=0)
    return SteadyPoint(speed_mps, slip, slip_angle_rad, load_N, float(last[0]), float(last[1]), float(last[2]),
                       load_N, settled, tire.t - t0, tire.max_body_displacement_m())


@dataclass(frozen=True)
class Ramp:
    """How a sweep point is reached from free rolling: slip and slip angle rise
    linearly at these rates (together, over the longer of the two times)."""

    slip_per_s: float = 2.0
    slip_angle_deg_per_s: float = 50.0


def ramp_to(tire: Tire, speed_mps: float, slip: float, slip_angle_rad: float, load_N: float,
            ramp: Ramp = Ramp(), dt_out: float = 1e-3, camber_rad: float = 0.0, turn_slip_per_m: float = 0.0) -> float:
    """Ramp the tire from its current kinematics' origin (s = 0, theta = 0, no camber or turn slip)
    to (slip, theta, camber, turn slip) at constant speed and load, linearly at `ramp`'s rates (the
    camber at the slip angle's); returns the ramp time (s)."""
    t_ramp = max(abs(slip) / ramp.slip_per_s, abs(math.degrees(slip_angle_rad)) / ramp.slip_angle_deg_per_s,
                 abs(math.degrees(camber_rad)) / ramp.slip_angle_deg_per_s)
    n = int(math.ceil(t_ramp / dt_out - 1e-9))
    R = tire.rolling_radius_m
    for k in range(n):
        f = (k + 0.5) / n  # kinematics at the middle of each output step, as in TireTestRig.run
        tire.synchronize(tire.t, wheel_state(speed_mps, f * slip, f * slip_angle_rad, load_N, R, f * camber_rad,
                                             f * turn_slip_per_m))
        tire.advance(dt_out)
    return n * dt_out


def free_rolling(tire: Tire, speed_mps: float, load_N: float, criterion: SettleCriterion = SettleCriterion()) -> Tire:
    """The tire reset and settled in straight free rolling (s = 0, theta = 0) at speed_mps and load_N:
    the defined start state of every sweep point (a fixed computation, so the same bits in any process)."""
    steady_state(tire, speed_mps, 0.0, 0.0, load_N, criterion, fresh=True)
    return tire


def ramped_point(start: Tire, speed_mps: float, slip: float, slip_angle_rad: float, load_N: float,
                 criterion: SettleCriterion = SettleCriterion(), ramp: Ramp = Ramp(), camber_rad: float = 0.0,
                 turn_slip_per_m: float = 0.0) -> tuple[SteadyPoint, Tire]:
    """A steady point reached from `start` (left untouched; see `free_rolling`) by `ramp_to`, then
    held until it settles.  Returns the point (time_s includes the ramp) and the tire after it."""
    tire = start.copy()
    t_ramp = ramp_to(tire, speed_mps, slip, slip_angle_rad, load_N, ramp, camber_rad=camber_rad,
                     turn_slip_per_m=turn_slip_per_m)
    pt = steady_state(tire, speed_mps, slip, slip_angle_rad, load_N, criterion, camber_rad=camber_rad,
                      turn_slip_per_m=turn_slip_per_m)
    return replace(pt, time_s=pt.time_s + t_ramp), tire


@dataclass(frozen=True)
class CurveFigures:
    """Derived figures of a curve (None where they do not apply)."""

    mu_max: float | None = None
    slip_at_mu_max: float | None = None
    mu_y_max: float | None = None
    slip_angle_at_mu_y_max_deg: float | None = None
    max_body_displacement_m: float | None = None
    extra: dict = field(default_factory=dict)


def curve_figures(points: list[SteadyPoint]) -> CurveFigures:
    """mu_max and s* from the points with slip varying, mu_y_max and theta* likewise."""
    slips = np.array([p.slip for p in points])
    angles = np.array([p.slip_angle_rad for p in points])
    mux = np.array([p.mu_x for p in points])
    muy = np.array([p.mu_y for p in points])
    out = {}
    if np.ptp(slips) > 0:
        i = int(np.argmax(mux))
        out.update(mu_max=float(mux[i]), slip_at_mu_max=float(slips[i]))
    if np.ptp(angles) > 0:
        i = int(np.argmax(muy))
        out.update(mu_y_max=float(muy[i]), slip_angle_at_mu_y_max_deg=float(np.degrees(angles[i])))
    out["max_body_displacement_m"] = float(max(p.max_body_displacement_m for p in points))
    return CurveFigures(**out)


def slip_stiffness(tire: Tire, speed_mps: float, load_N: float, ds: float = 0.002,
                   criterion: SettleCriterion = SettleCriterion()) -> float:
    """C_x = dFx/ds at s = 0 in N per unit slip (central difference at +-ds, braking positive)."""
    a = steady_state(tire, speed_mps, ds, 0.0, load_N, criterion, fresh=True)
    b = steady_state(tire, speed_mps, -ds, 0.0, load_N, criterion, fresh=True)
    return (b.fx_N - a.fx_N) / (2 * ds)


def cornering_stiffness(tire: Tire, speed_mps: float, load_N: float, dtheta_rad: float = math.radians(0.2),
                        criterion: SettleCriterion = SettleCriterion()) -> float:
    """C_alpha = dFy/dtheta at theta = 0 in N/rad (positive)."""
    a = steady_state(tire, speed_mps, 0.0, dtheta_rad, load_N, criterion, fresh=True)
    b = steady_state(tire, speed_mps, 0.0, -dtheta_rad, load_N, criterion, fresh=True)
    return (b.fy_N - a.fy_N) / (2 * dtheta_rad)
