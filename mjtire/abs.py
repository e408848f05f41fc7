"""ABS controllers for a braked wheel (MODEL.md section 8).

Each controller is a small object with `reset()` and
`update(t, measurement) -> brake_torque_Nm`, usable in any simulation loop:
call `update` every physics step (or at least at every control instant) with
the current time and an `AbsMeasurement`.  The brake torque M_B changes only
at the control instants t_n = t_0 + n dt_c (t_0 the time of the first update
after `reset()`), by steps of dM, and is held in between; it never goes below
zero (nor above `max_torque_Nm`).

- `KnownSlipAbs` (a): the optimum slip s* is known; raise M_B when
  s(t_n) < s*, lower it otherwise.
- `GradientAbs` (b): s* unknown; lower M_B when [F(t_n) > F(t_{n-1}) and
  s(t_n) < s(t_{n-1})] or [F(t_n) < F(t_{n-1}) and s(t_n) > s(t_{n-1})]
  (the friction falls while slip grows: past the peak), raise it otherwise.
  F is the braking friction magnitude.
- `WheelDecelAbs` (c): production style, uses only the wheel speed omega.
  The wheel's deceleration a_w = -R_e d(omega)/dt (from omega at successive
  control instants) is compared with thresholds: while applying, M_B rises by
  dM per period (by 2 dM while below `reapply_fraction` of the torque at the
  last release); when a_w exceeds `release_decel_mps2` (more than the car can
  decelerate on any dry road: the wheel is about to lock) it releases by
  `release_steps` dM per period until the wheel stops decelerating faster
  than `hold_decel_mps2`, holds while the wheel spins back up, and re-applies
  once the spin-up is over (a_w > -hold_decel_mps2).

Sampling: with `sampling = "instant"` (the default, as MODEL.md states the
rules) a decision at t_n sees the measurement at t_n; with `sampling =
"mean"` it sees the mean of the measurements passed to `update` since the
previous decision, as an ECU filters its signals.  The gradient rule (b)
compares successive values, and instantaneous samples every 30 ms alias the
tire's ~36 Hz belt-rim oscillation, so that it chooses almost at random
(quarter car, 27 -> 10 m/s: mu_eff 0.20 instant, 0.56 mean); the shipped
abs_gradient scenario uses "mean".  For (a) the mean's half-period lag costs
more than the noise (0.75 instant, 0.60 mean), and (c) differentiates omega
itself, so both keep "instant".

The control period must be an integer multiple of the physics step; pass
`physics_dt_s` to have that checked (`AbsError` otherwise).  Measurements of
car speed are used by (a) and (b) only through the slip the caller derives;
(c) ignores slip, force and car speed.
"""

from __future__ import annotations

import math

from ._records import record


class AbsError(ValueError):
    """A controller parameter is wrong (the message names it)."""


@record
class AbsMeasurement:
    """What an ABS may see at one instant.

    slip: longitudinal slip s (> 0 braking); braking_force_N: |F_x| of the tire
    on the road (>= 0 in braking); omega_radps: wheel spin; car_speed_mps: v_c
    (None where the controller must not know it, as for production ABS).
    """

    slip: float
    braking_force_N: float
    omega_radps: float
    car_speed_mps: float | None = None


def check_period(period_s: float, physics_dt_s: float) -> int:
    """Physics steps per control period; AbsError unless it is a positive integer."""
    if not (period_s > 0 and math.isfinite(period_s)):
        raise AbsError(f"control period must be a positive number of seconds, got {period_s!r}")
    if not (physics_dt_s > 0 and math.isfinite(physics_dt_s)):
        raise AbsError(f"physics step must be a positive number of seconds, got {physics_dt_s!r}")
    n = period_s / physics_dt_s
    if abs(n - round(n)) > 1e-6 * max(1.0, n) or round(n) < 1:
        raise AbsError(f"control period {period_s:g} s is not an integer multiple of the physics step "
                       f"{physics_dt_s:g} s ({n:.4g} steps); use e.g. {max(round(n), 1) * physics_dt_s:g} s")
    return int(round(n))


class AbsController:
    """Base: holds M_B between control instants; subclasses write `_decide(t, m) -> new torque`."""

    name = "base"

    def __init__(self, torque_step_Nm: float = 200.0, period_s: float = 0.03, physics_dt_s: float | None = None,
                 initial_torque_Nm: float = 0.0, max_torque_Nm: float = math.inf, sampling: str = "instant"):
        if sampling not in ("mean", "instant"):
            raise AbsError(f"sampling must be 'mean' or 'instant', got {sampling!r}")
        self.sampling = sampling
        if not (torque_step_Nm > 0 and math.isfinite(torque_step_Nm)):
            raise AbsError(f"torque_step_Nm must be a positive number, got {torque_step_Nm!r}")
        if not (initial_torque_Nm >= 0 and math.isfinite(initial_torque_Nm)):
            raise AbsError(f"initial_torque_Nm must be a non-negative number, got {initial_torque_Nm!r}")
        if not (max_torque_Nm > 0):
            raise AbsError(f"max_torque_Nm must be positive, got {max_torque_Nm!r}")
        if not (period_s > 0 and math.isfinite(period_s)):
            raise AbsError(f"period_s must be a positive number, got {period_s!r}")
        self.steps_per_period = check_period(period_s, physics_dt_s) if physics_dt_s is not None else None
        self.torque_step_Nm = float(torque_step_Nm)
        self.period_s = float(period_s)
        self.initial_torque_Nm = float(initial_torque_Nm)
        self.max_torque_Nm = float(max_torque_Nm)
        self.reset()

    def reset(self) -> None:
        self.torque_Nm = self.initial_torque_Nm
        self._t_next: float | None = None
        self._n = 0
        self.decisions = 0
        self._sums = [0.0, 0.0, 0.0, 0.0]
        self._count = 0

    def _sampled(self, m: AbsMeasurement) -> AbsMeasurement:
        """The measurement a decision sees (see the module docstring), and a fresh period."""
        if self.sampling == "instant" or self._count == 0:
            out = m
        else:
            s, f, w, v = (x / self._count for x in self._sums)
            out = AbsMeasurement(s, f, w, v if m.car_speed_mps is not None else None)
        self._sums = [0.0, 0.0, 0.0, 0.0]
        self._count = 0
        return out

    def update(self, t: float, m: AbsMeasurement) -> float:
        """The brake torque (N m, >= 0) to apply from t on."""
        if self._t_next is None:
            self._t0 = float(t)
            self._t_next = float(t)
        sums = self._sums
        sums[0] += m.slip
        sums[1] += m.braking_force_N
        sums[2] += m.omega_radps
        sums[3] += m.car_speed_mps or 0.0
        self._count += 1
        if t >= self._t_next - 1e-9 * self.period_s - 1e-12:
            new = self._decide(t, self._sampled(m))
            self.torque_Nm = min(max(float(new), 0.0), self.max_torque_Nm)
            self._n += 1
            self._t_next = self._t0 + self._n * self.period_s
            self.decisions += 1
        return self.torque_Nm

    def _decide(self, t: float, m: AbsMeasurement) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}(dM={self.torque_step_Nm:g} N m, dt_c={self.period_s:g} s)"


class KnownSlipAbs(AbsController):
    """(a) Raise M_B by dM when s < s*, lower it otherwise.

    target_slip None: s* is found later (`set_target`, e.g. from the tire's own
    mu-slip peak, `mjtire.slip_target.optimum_slip`); deciding before is an error.
    """

    name = "known_slip"

    def __init__(self, target_slip: float | None = 0.05, **kw):
        self.target_slip = None
        if target_slip is not None:
            self.set_target(target_slip)
        super().__init__(**kw)

    def set_target(self, target_slip: float) -> None:
        if not (0 < target_slip < 1):
            raise AbsError(f"target_slip must be between 0 and 1, got {target_slip!r}")
        self.target_slip = float(target_slip)

    def _decide(self, t, m):
        if self.target_slip is None:
            raise AbsError("target_slip is 'auto' and was never set (KnownSlipAbs.set_target)")
        dM = self.torque_step_Nm
        return self.torque_Nm + dM if m.slip < self.target_slip else self.torque_Nm - dM


class GradientAbs(AbsController):
    """(b) Raise M_B while friction and slip move together, lower it when they move apart."""

    name = "gradient"

    def reset(self) -> None:
        super().reset()
        self._prev: tuple[float, float] | None = None

    def _decide(self, t, m):
        dM = self.torque_step_Nm
        F, s = m.braking_force_N, m.slip
        lower = False
        if self._prev is not None:
            F0, s0 = self._prev
            lower = (F > F0 and s < s0) or (F < F0 and s > s0)
        self._prev = (F, s)
        return self.torque_Nm - dM if lower else self.torque_Nm + dM


class WheelDecelAbs(AbsController):
    """(c) Wheel-deceleration ABS: only omega is used (see the module docstring)."""

    name = "wheel_decel"

    def __init__(self, wheel_radius_m: float = 0.316, release_decel_mps2: float = 1.4 * 9.81,
                 hold_decel_mps2: float = 0.3 * 9.81, release_steps: int = 2, reapply_fraction: float = 0.8, **kw):
        if not (wheel_radius_m > 0):
            raise AbsError(f"wheel_radius_m must be positive, got {wheel_radius_m!r}")
        if not (release_decel_mps2 > hold_decel_mps2 >= 0):
            raise AbsError("need release_decel_mps2 > hold_decel_mps2 >= 0, got "
                           f"{release_decel_mps2!r} and {hold_decel_mps2!r}")
        if not (isinstance(release_steps, int) and release_steps >= 1):
            raise AbsError(f"release_steps must be an integer >= 1, got {release_steps!r}")
        if not (0 <= reapply_fraction <= 1):
            raise AbsError(f"reapply_fraction must be in [0, 1], got {reapply_fraction!r}")
        self.wheel_radius_m = float(wheel_radius_m)
        self.release_decel_mps2 = float(release_decel_mps2)
        self.hold_decel_mps2 = float(hold_decel_mps2)
        self.release_steps = release_steps
        self.reapply_fraction = float(reapply_fraction)
        super().__init__(**kw)

    def reset(self) -> None:
        super().reset()
        self.phase = "apply"
        self._omega_prev: float | None = None
        self._t_prev = 0.0
        self._torque_at_release = math.inf
        self.wheel_decel_mps2 = 0.0

    def _decide(self, t, m):
        dM, M = self.torque_step_Nm, self.torque_Nm
        if self._omega_prev is None or t <= self._t_prev:
            a = 0.0
        else:
            a = -(m.omega_radps - self._omega_prev) / (t - self._t_prev) * self.wheel_radius_m
        self._omega_prev, self._t_prev = m.omega_radps, t
        self.wheel_decel_mps2 = a
        if self.phase == "apply" and a > self.release_decel_mps2:
            self.phase = "release"
            self._torque_at_release = M
        elif self.phase == "release" and a < self.hold_decel_mps2:
            self.phase = "hold"
        elif self.phase == "hold" and a > -self.hold_decel_mps2:
            self.phase = "apply"
        if self.phase == "release":
            return M - self.release_steps * dM
        if self.phase == "hold":
            return M
        fast = M < self.reapply_fraction * self._torque_at_release
        return M + (2 * dM if fast else dM)


ALGORITHMS = {"known_slip": KnownSlipAbs, "gradient": GradientAbs, "wheel_decel": WheelDecelAbs}
