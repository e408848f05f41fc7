"""Drivers for a car: steering profiles, a path follower, a speed controller, a brake pedal.

Each driver is a small object with `reset()` and `update(t, state) -> command`,
usable in any simulation loop (like the ABS controllers of `mjtire.abs`):
call `update` every physics step with the time t (s) and a `CarState`
(open-loop profiles ignore it; pass None).

Sign conventions (ISO 8855, z up): x forward, y left; yaw positive
counter-clockwise seen from above; a positive road-wheel steer angle turns
the car left (positive yaw rate).  Steer commands are road-wheel angles in
radians (the car's; the runner shares it between the front wheels with
`ackermann_steer` and drives the steering wheel through the steering
ratio), drive torques N m (> 0 forward), brake torques N m (>= 0).

- `StepSteer`: ISO 7401 step, a ramp from 0 to the amplitude in `rise_s`
  (the standard asks for a steering input faster than 0.15 s... 0.2 s).
- `RampSteer`: a steady ramp at `rate_degps` up to the amplitude.
- `SineDwellSteer`: FMVSS 126 sine with dwell: A sin(2 pi f (t - t0)) up to
  its second peak (3/4 of a period), held there for `dwell_s`, then the last
  quarter period back to zero.  `end_of_steer_s` is the completion of steer.
- `TableSteer`: linear interpolation in a (time, angle) table, held at the ends.
- `FeedforwardFollower`: follows a polyline with the path's curvature as
  feed-forward and a look-ahead feedback on the lateral and heading errors
  (Kapania and Gerdes 2015; its docstring): no corner cutting.
- `ackermann_steer`: the left and right road-wheel angles for a share of
  Ackermann geometry.
- `PurePursuit`: follows a polyline (x, y in m, world frame) with the
  pure-pursuit law of Coulter (1992), "Implementation of the pure pursuit
  path tracking algorithm", CMU-RI-TR-92-01: from the rear axle, aim at the
  point on the path one look-ahead distance L_d ahead, at angle alpha from
  the heading, and steer delta = atan(2 l sin(alpha) / L_d), l the
  wheelbase; L_d = max(min_lookahead_m, lookahead_time_s * v).
- `SpeedController`: a PI controller on the total drive torque holding a
  target speed, optionally raised at `ramp_mps2` from `ramp_start_s` (ISO
  4138's slowly increasing speed), with a feed-forward of the ramp's
  inertial force.
- `BrakePedal`: from `start_s`, a deceleration demand (or a total torque)
  turned into per-wheel brake torques with a front/rear split.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class DriverError(ValueError):
    """A driver parameter is wrong (the message names it)."""


@dataclass(frozen=True)
class CarState:
    """What a driver may see: the reference point's position x_m, y_m (world),
    yaw_rad (heading, counter-clockwise from world x), vx_mps, vy_mps (velocity
    in the heading frame: forward, left) and yaw_rate_radps."""

    x_m: float
    y_m: float
    yaw_rad: float
    vx_mps: float
    vy_mps: float = 0.0
    yaw_rate_radps: float = 0.0

    @property
    def speed_mps(self) -> float:
        return math.hypot(self.vx_mps, self.vy_mps)


def _finite(value: float, name: str, minimum: float | None = None) -> float:
    v = float(value)
    if not math.isfinite(v) or (minimum is not None and v < minimum):
        raise DriverError(f"{name} must be a finite number{'' if minimum is None else f' >= {minimum:g}'}, got {value!r}")
    return v


class StepSteer:
    """ISO 7401 step steer: 0 before start_s, then a linear rise to amplitude in rise_s."""

    def __init__(self, amplitude_deg: float, start_s: float = 0.5, rise_s: float = 0.15):
        self.amplitude_rad = math.radians(_finite(amplitude_deg, "amplitude_deg"))
        self.start_s = _finite(start_s, "start_s")
        self.rise_s = _finite(rise_s, "rise_s", 0.0)

    def reset(self) -> None:
        pass

    def update(self, t: float, state: CarState | None = None) -> float:
        if t <= self.start_s:
            return 0.0
        if self.rise_s == 0.0 or t >= self.start_s + self.rise_s:
            return self.amplitude_rad
        return self.amplitude_rad * (t - self.start_s) / self.rise_s

    @property
    def half_steer_s(self) -> float:
        """When the steer reaches half its amplitude (ISO 7401's time origin)."""
        return self.start_s + 0.5 * self.rise_s


class RampSteer:
    """A steer ramp at rate_degps from start_s, held at amplitude_deg (its sign gives the direction)."""

    def __init__(self, amplitude_deg: float, rate_degps: float, start_s: float = 0.5):
        self.amplitude_rad = math.radians(_finite(amplitude_deg, "amplitude_deg"))
        self.rate_radps = math.radians(_finite(rate_degps, "rate_degps", 0.0))
        if self.rate_radps == 0.0:
            raise DriverError("rate_degps must be positive")
        self.start_s = _finite(start_s, "start_s")

    def reset(self) -> None:
        pass

    def update(self, t: float, state: CarState | None = None) -> float:
        mag = min(max(t - self.start_s, 0.0) * self.rate_radps, abs(self.amplitude_rad))
        return math.copysign(mag, self.amplitude_rad)


class SineDwellSteer:
    """FMVSS 126 sine with dwell (module docstring); amplitude's sign: the first lobe's direction."""

    def __init__(self, amplitude_deg: float, frequency_Hz: float = 0.7, dwell_s: float = 0.5, start_s: float = 0.5):
        self.amplitude_rad = math.radians(_finite(amplitude_deg, "amplitude_deg"))
        self.frequency_Hz = _finite(frequency_Hz, "frequency_Hz", 0.0)
        if self.frequency_Hz == 0.0:
            raise DriverError("frequency_Hz must be positive")
        self.dwell_s = _finite(dwell_s, "dwell_s", 0.0)
        self.start_s = _finite(start_s, "start_s")

    def reset(self) -> None:
        pass

    @property
    def end_of_steer_s(self) -> float:
        """Completion of steer (COS): one period plus the dwell after start_s."""
        return self.start_s + 1.0 / self.frequency_Hz + self.dwell_s

    def update(self, t: float, state: CarState | None = None) -> float:
        tau = t - self.start_s
        period = 1.0 / self.frequency_Hz
        if tau <= 0.0 or t >= self.end_of_steer_s:
            return 0.0
        if tau < 0.75 * period:
            phase = tau
        elif tau < 0.75 * period + self.dwell_s:
            phase = 0.75 * period
        else:
            phase = tau - self.dwell_s
        return self.amplitude_rad * math.sin(2.0 * math.pi * self.frequency_Hz * phase)


class TableSteer:
    """Road-wheel angle interpolated linearly in a table of (time_s, angle_deg), held at the ends."""

    def __init__(self, times_s, angles_deg):
        t = np.asarray(times_s, dtype=float)
        a = np.asarray(angles_deg, dtype=float)
        if t.ndim != 1 or t.shape != a.shape or len(t) < 1:
            raise DriverError("times_s and angles_deg must be lists of the same non-zero length")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))) or np.any(np.diff(t) <= 0):
            raise DriverError("times_s must be finite and strictly increasing, angles_deg finite")
        self.times_s, self.angles_rad = t, np.radians(a)

    def reset(self) -> None:
        pass

    def update(self, t: float, state: CarState | None = None) -> float:
        return float(np.interp(t, self.times_s, self.angles_rad))


class Polyline:
    """A path as a polyline (n, 2) of world (x, y) points in driving order, m.

    Arc length, points, headings and curvatures along it, and the projection
    of a position within a window ahead of a running progress (so a path
    that crosses itself is followed in order).  `closed`: the last point
    joins the first (a circle).
    """

    def __init__(self, path_xy_m, closed: bool = False):
        p = np.asarray(path_xy_m, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2 or not np.all(np.isfinite(p)):
            raise DriverError("path_xy_m must be at least two finite (x, y) points")
        if closed:
            p = np.vstack([p, p[:1]])
        seg = np.diff(p, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        if np.any(length <= 0):
            raise DriverError("path_xy_m has repeated consecutive points")
        self.xy_m, self.closed = p, bool(closed)
        self.s_m = np.concatenate([[0.0], np.cumsum(length)])
        self.length_m = float(self.s_m[-1])
        # Heading per segment (unwrapped, at its midpoint); curvature at the vertices as
        # d(heading)/ds between segment midpoints (zero at an open path's ends).
        heading = np.unwrap(np.arctan2(seg[:, 1], seg[:, 0]))
        mid = 0.5 * (self.s_m[1:] + self.s_m[:-1])
        kappa = np.zeros(len(p))
        kappa[1:-1] = np.diff(heading) / np.diff(mid)
        if closed:  # the neighbouring segments across the join, so that interpolation wraps
            turn = (heading[0] - heading[-1] + math.pi) % (2 * math.pi) - math.pi
            kappa[0] = kappa[-1] = turn / (mid[0] + self.length_m - mid[-1])
            mid = np.concatenate([[mid[-1] - self.length_m], mid, [mid[0] + self.length_m]])
            heading = np.concatenate([[heading[0] - turn], heading, [heading[-1] + turn]])
        self._mid, self._heading, self._kappa = mid, heading, kappa

    def _wrap(self, s: float) -> float:
        return s % self.length_m if self.closed else min(max(s, 0.0), self.length_m)

    def point_at(self, s: float) -> np.ndarray:
        s = self._wrap(s)
        return np.array([np.interp(s, self.s_m, self.xy_m[:, 0]), np.interp(s, self.s_m, self.xy_m[:, 1])])

    def heading_at(self, s: float) -> float:
        """Path heading (rad, counter-clockwise from world x) at arc length s, linear between the
        segments' midpoints (a chord's direction belongs to its middle)."""
        return float(np.interp(self._wrap(s), self._mid, self._heading))

    def curvature_at(self, s: float) -> float:
        """Path curvature (1/m, > 0 turning left) at arc length s, linear between vertices."""
        return float(np.interp(self._wrap(s), self.s_m, self._kappa))

    def project(self, q: np.ndarray, progress_m: float, behind_m: float = 1.0, ahead_m: float = 20.0):
        """(arc length, signed distance, > 0 left of the path) of the nearest point to q within
        [progress - behind, progress + ahead]."""
        best = (math.inf, progress_m, 0.0)
        lo, hi = progress_m - behind_m, progress_m + ahead_m
        for k in range(len(self.s_m) - 1):
            s0, s1 = self.s_m[k], self.s_m[k + 1]
            for shift in ((0.0, self.length_m) if self.closed else (0.0,)):
                if s1 + shift < lo or s0 + shift > hi:
                    continue
                a, b = self.xy_m[k], self.xy_m[k + 1]
                ab = b - a
                u = min(max(float(np.dot(q - a, ab) / np.dot(ab, ab)), 0.0), 1.0)
                foot = a + u * ab
                dist = float(np.hypot(*(q - foot)))
                if dist < best[0]:
                    side = ab[0] * (q - a)[1] - ab[1] * (q - a)[0]
                    best = (dist, s0 + shift + u * (s1 - s0), math.copysign(dist, side))
        return best[1], best[2]


class _PathFollower:
    """What both path followers keep: the path, the progress along it (it only moves forward,
    so a path that crosses itself is followed in order) and the last cross-track distance
    (m, > 0 left of the path)."""

    def __init__(self, path_xy_m, closed: bool):
        self.path = Polyline(path_xy_m, closed)

    def reset(self) -> None:
        self._progress_m = 0.0
        self.cross_track_m = 0.0

    def _track(self, q: np.ndarray) -> None:
        arc, self.cross_track_m = self.path.project(q, self._progress_m)
        self._progress_m = max(self._progress_m, arc)


class PurePursuit(_PathFollower):
    """Pure-pursuit path follower on a polyline (module docstring).

    path_xy_m: (n, 2) points in driving order; wheelbase_m; rear_axle_offset_m:
    the rear axle's distance behind the state's reference point; the look-ahead
    L_d = max(min_lookahead_m, lookahead_time_s * v); max_steer_rad clips the
    command.  `closed`: the path's last point joins its first (a circle).
    """

    def __init__(self, path_xy_m, wheelbase_m: float, rear_axle_offset_m: float = 0.0, lookahead_time_s: float = 0.6,
                 min_lookahead_m: float = 4.0, max_steer_rad: float = 0.6, closed: bool = False):
        super().__init__(path_xy_m, closed)
        self.wheelbase_m = _finite(wheelbase_m, "wheelbase_m", 0.0)
        self.rear_axle_offset_m = _finite(rear_axle_offset_m, "rear_axle_offset_m")
        self.lookahead_time_s = _finite(lookahead_time_s, "lookahead_time_s", 0.0)
        self.min_lookahead_m = _finite(min_lookahead_m, "min_lookahead_m", 0.0)
        if self.min_lookahead_m == 0.0 and self.lookahead_time_s == 0.0:
            raise DriverError("give a positive min_lookahead_m or lookahead_time_s")
        self.max_steer_rad = _finite(max_steer_rad, "max_steer_rad", 0.0)
        self.reset()

    def update(self, t: float, state: CarState) -> float:
        c, s = math.cos(state.yaw_rad), math.sin(state.yaw_rad)
        rear = np.array([state.x_m - self.rear_axle_offset_m * c, state.y_m - self.rear_axle_offset_m * s])
        self._track(rear)
        ld = max(self.min_lookahead_m, self.lookahead_time_s * abs(state.vx_mps))
        # The goal: the first path point ahead at distance ld from the rear axle (walk along the arc).
        target = self.path.point_at(self._progress_m + ld)
        step = 0.25
        for k in range(1, 400):
            p = self.path.point_at(self._progress_m + k * step)
            if math.hypot(*(p - rear)) >= ld:
                target = p
                break
        dx, dy = target - rear
        alpha = math.atan2(-s * dx + c * dy, c * dx + s * dy)
        dist = max(math.hypot(dx, dy), 1e-6)
        delta = math.atan(2.0 * self.wheelbase_m * math.sin(alpha) / dist)
        return min(max(delta, -self.max_steer_rad), self.max_steer_rad)


class FeedforwardFollower(_PathFollower):
    """Path follower with curvature feed-forward and look-ahead feedback.

    After Kapania and Gerdes (2015), "Design of a feedback-feedforward
    steering controller for accurate path tracking and stability at the
    limits of handling", Vehicle System Dynamics 53(12):

        delta = (l + K_ug v^2) kappa  -  k_p (e + x_la dpsi)

    kappa: the path's curvature `preview_s` ahead of the car (the steering
    and the tires' lag); l: wheelbase; K_ug: the driver's understeer
    gradient in rad per m/s^2; e: the reference point's lateral distance
    from the path (m, > 0 left); dpsi: heading minus path heading (rad);
    k_p (rad/m) and x_la (m): the look-ahead gain and distance (the paper's
    0.053 rad/m and 14.2 m at 1 g-capable speeds).  Road-wheel angle in rad,
    clipped to +-max_steer_rad.  Unlike pure pursuit it does not cut corners:
    the feed-forward steers the path's own curvature, the feedback only
    corrects the error.
    """

    def __init__(self, path_xy_m, wheelbase_m: float, understeer_deg_per_g: float = 2.5, gain_radpm: float = 0.053,
                 lookahead_m: float = 14.2, preview_s: float = 0.1, max_steer_rad: float = 0.6, closed: bool = False):
        super().__init__(path_xy_m, closed)
        self.wheelbase_m = _finite(wheelbase_m, "wheelbase_m", 0.0)
        self.understeer_radpmps2 = math.radians(_finite(understeer_deg_per_g, "understeer_deg_per_g")) / 9.80665
        self.gain_radpm = _finite(gain_radpm, "gain_radpm", 0.0)
        self.lookahead_m = _finite(lookahead_m, "lookahead_m", 0.0)
        self.preview_s = _finite(preview_s, "preview_s", 0.0)
        self.max_steer_rad = _finite(max_steer_rad, "max_steer_rad", 0.0)
        self.reset()

    def update(self, t: float, state: CarState) -> float:
        self._track(np.array([state.x_m, state.y_m]))
        v = abs(state.vx_mps)
        kappa = self.path.curvature_at(self._progress_m + v * self.preview_s)
        dpsi = (state.yaw_rad - self.path.heading_at(self._progress_m) + math.pi) % (2 * math.pi) - math.pi
        delta = ((self.wheelbase_m + self.understeer_radpmps2 * v * v) * kappa
                 - self.gain_radpm * (self.cross_track_m + self.lookahead_m * dpsi))
        return min(max(delta, -self.max_steer_rad), self.max_steer_rad)


def ackermann_steer(delta_rad: float, wheelbase_m: float, track_m: float, share: float) -> tuple[float, float]:
    """(left, right) road-wheel angles (rad) for the car's steer angle delta: the share (0..1) of
    the way from parallel steer (delta at both wheels) to Ackermann's geometry, whose wheel axes
    meet on the rear axle's line at the radius l / tan(delta): atan(l / (l / tan(delta) -+ t / 2))."""
    if share == 0.0 or delta_rad == 0.0:
        return delta_rad, delta_rad
    radius = wheelbase_m / math.tan(delta_rad)  # |radius| > t / 2 within any real steer range
    left = math.atan(wheelbase_m / (radius - 0.5 * track_m))
    right = math.atan(wheelbase_m / (radius + 0.5 * track_m))
    return delta_rad + share * (left - delta_rad), delta_rad + share * (right - delta_rad)


class SpeedController:
    """PI control of the total drive torque (N m, both signs) to hold a target speed.

    target(t) = target_mps + ramp_mps2 * max(0, t - ramp_start_s) (capped at
    max_target_mps).  torque = R (m a_ff + kp m e + ki m integral(e)),
    e = target - v, a_ff the ramp rate while it ramps; clipped to
    +-max_torque_Nm (anti-windup: the integral stops while clipped).
    mass_kg and wheel_radius_m scale the gains so that kp (1/s) and ki (1/s^2)
    are per unit mass.
    """

    def __init__(self, target_mps: float, mass_kg: float, wheel_radius_m: float, kp_per_s: float = 2.0,
                 ki_per_s2: float = 0.5, max_torque_Nm: float = 6000.0, ramp_mps2: float = 0.0,
                 ramp_start_s: float = 0.0, max_target_mps: float = math.inf):
        self.target_mps = _finite(target_mps, "target_mps", 0.0)
        self.mass_kg = _finite(mass_kg, "mass_kg", 0.0)
        self.wheel_radius_m = _finite(wheel_radius_m, "wheel_radius_m", 0.0)
        self.kp_per_s = _finite(kp_per_s, "kp_per_s", 0.0)
        self.ki_per_s2 = _finite(ki_per_s2, "ki_per_s2", 0.0)
        self.max_torque_Nm = _finite(max_torque_Nm, "max_torque_Nm", 0.0)
        self.ramp_mps2 = _finite(ramp_mps2, "ramp_mps2")
        self.ramp_start_s = _finite(ramp_start_s, "ramp_start_s")
        self.max_target_mps = float(max_target_mps)
        self.reset()

    def reset(self) -> None:
        self._integral = 0.0
        self._t: float | None = None

    def target_at(self, t: float) -> float:
        return min(self.target_mps + self.ramp_mps2 * max(0.0, t - self.ramp_start_s), self.max_target_mps)

    def update(self, t: float, state: CarState) -> float:
        dt = 0.0 if self._t is None else max(t - self._t, 0.0)
        self._t = t
        target = self.target_at(t)
        e = target - state.vx_mps
        ramping = t > self.ramp_start_s and target < self.max_target_mps
        a_ff = self.ramp_mps2 if ramping else 0.0
        force = self.mass_kg * (a_ff + self.kp_per_s * e + self.ki_per_s2 * (self._integral + e * dt))
        torque = force * self.wheel_radius_m
        if abs(torque) < self.max_torque_Nm:
            self._integral += e * dt
        return min(max(torque, -self.max_torque_Nm), self.max_torque_Nm)


@dataclass(frozen=True)
class BrakeCommand:
    """Brake torque per wheel of each axle (N m, >= 0)."""

    front_Nm: float
    rear_Nm: float


class BrakePedal:
    """From start_s, per-wheel brake torques for a deceleration demand or a total torque.

    decel_mps2: total torque = m a R (the torque that would decelerate the car
    at a with no other resistance; the tire's slip makes the real
    deceleration a little different); or torque_Nm: the total brake torque.
    front_share: the front axle's part (each front wheel gets half of it).
    rise_s: the pedal's linear rise time.
    """

    def __init__(self, mass_kg: float, wheel_radius_m: float, decel_mps2: float | None = None,
                 torque_Nm: float | None = None, front_share: float = 0.7, start_s: float = 0.0, rise_s: float = 0.1):
        if (decel_mps2 is None) == (torque_Nm is None):
            raise DriverError("give decel_mps2 or torque_Nm (one of them)")
        self.mass_kg = _finite(mass_kg, "mass_kg", 0.0)
        self.wheel_radius_m = _finite(wheel_radius_m, "wheel_radius_m", 0.0)
        self.total_Nm = (_finite(torque_Nm, "torque_Nm", 0.0) if torque_Nm is not None
                         else _finite(decel_mps2, "decel_mps2", 0.0) * self.mass_kg * self.wheel_radius_m)
        self.front_share = _finite(front_share, "front_share", 0.0)
        if self.front_share > 1.0:
            raise DriverError(f"front_share must be in [0, 1], got {front_share!r}")
        self.start_s = _finite(start_s, "start_s")
        self.rise_s = _finite(rise_s, "rise_s", 0.0)

    def reset(self) -> None:
        pass

    def update(self, t: float, state: CarState | None = None) -> BrakeCommand:
        if t < self.start_s:
            return BrakeCommand(0.0, 0.0)
        frac = 1.0 if self.rise_s == 0.0 else min((t - self.start_s) / self.rise_s, 1.0)
        total = self.total_Nm * frac
        return BrakeCommand(0.5 * total * self.front_share, 0.5 * total * (1.0 - self.front_share))
