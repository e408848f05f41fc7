"""The kernel's friction against the cold-hot law, column by column (MODEL.md sections 2, 6).

Every tread column in contact must carry the stress mu p of the law at its own
sliding speed v and slid distance r,

    mu = mu_cold(v) exp(-r / r0) + mu_hot(v) (1 - exp(-r / r0)),

with r the distance slid since the block entered the footprint.  The
reference evaluates the law from the law's table with numpy (not the
kernel's lookup), and the tire takes one tread step per body step, so that
two consecutive snapshots hold each column's state before and after one
friction solve.  The kernel (BDF2, `mjtire.lattice.kernels.tread_step`)
evaluates the cold weight at the step's end, the slid distance's
trapezoidal step with a guessed speed, r_prev + h (nu_prev + g) / 2 (g the
speed extrapolated linearly in ln nu from the last two steps, held within
a factor 4 of nu_prev), and integrates r with the trapezoidal rule; the
reference does the same.  A column entering the
footprint takes a backward-Euler step instead (its own speed in both), so
these checks leave the entering columns to the test that they start cold.
"""

import math

import numpy as np
import pytest

from mjtire import Tire, TireParams, WheelState
from mjtire.friction import SLIDING_TOL
from mjtire.rig import wheel_state


@pytest.fixture(scope="module")
def tire():
    """The default tire with one tread step per body step (dt = 1e-4 s)."""
    return Tire(TireParams().replace(body_substeps=1))


def law_mu(law, v, r_mid):
    """mu of the cold-hot law from its table: linear in log10 v, weight exp(-r/r0)."""
    grid = law.log10v_min + law.dlog10v * np.arange(law.table.shape[1])
    x = np.log10(v)
    w = np.exp(-np.asarray(r_mid) / law.r0_m)
    return w * np.interp(x, grid, law.table[0]) + (1 - w) * np.interp(x, grid, law.table[1])


def two_snapshots(tire, wheel, t_settle=0.15):
    """The snapshot after one tread step, the columns' slid distance and speed before it, the
    speed the kernel guessed for it (see the module doc), and which columns have just entered."""
    tire.reset()
    tire.synchronize(0.0, wheel)
    tire.advance(t_settle)
    snaps = [tire.tread_snapshot()]
    for _ in range(2):
        tire.advance(tire.params.dt_s)
        snaps.append(tire.tread_snapshot())
    after = snaps[-1]
    earlier, before = ({(j, k): (r, nu) for j, k, r, nu in zip(s["row"], s["column"], s["slid_m"],
                                                               s["sliding_speed_mps"])} for s in snaps[:2])
    keys = list(zip(after["row"], after["column"]))
    # A column not in contact before has just entered: r and the previous speed start at 0.
    r_prev, nu_prev = np.array([before[key] if key in before else (0.0, 0.0) for key in keys]).T
    nu_prev2 = np.array([earlier[key][1] if key in before and key in earlier else 0.0 for key in keys])
    guess = np.where(nu_prev2 > 0.0, nu_prev ** 2 / np.where(nu_prev2 > 0.0, nu_prev2, 1.0), nu_prev)
    guess = np.where((guess > 0.25 * nu_prev) & (guess < 4.0 * nu_prev), guess, nu_prev)
    after["guess_mps"] = guess
    entered = np.array([key not in before for key in keys])
    return after, r_prev, nu_prev, entered


@pytest.mark.parametrize("slip, angle_deg", [(0.1, 0.0), (0.05, 2.0), (1.0, 0.0)],
                         ids=["braking", "combined", "locked"])
def test_every_column_carries_the_law_at_its_speed_and_slid_distance(tire, slip, angle_deg):
    after, r_prev, nu_prev, _ = two_snapshots(tire, wheel_state(27.0, slip, math.radians(angle_deg), 2000.0,
                                                                 tire.rolling_radius_m))
    h = tire.params.dt_s
    nu, p = after["sliding_speed_mps"], after["pressure_Pa"]
    mu = np.hypot(after["stress_x_Pa"], after["stress_y_Pa"]) / p
    sliding = (nu > 1e-3) & (nu_prev > 0.0)  # sliding, and in contact the step before too
    assert sliding.mean() > 0.3  # the comparison is about sliding rubber, not only stuck columns
    ref = np.where(sliding, law_mu(tire.friction, np.maximum(nu, 1e-300),
                                 r_prev + 0.5 * h * (nu_prev + after["guess_mps"])), 0.0)
    # The implicit solve stops at |residual| <= SLIDING_TOL * trial speed; in mu that is
    # SLIDING_TOL (nu / c + mu) with c = beta g N the column's friction-to-speed factor (BDF2's beta = 1.5 / h).
    c = tire.tread.beta[0] * tire.tread.green[0, -1] * p * tire.tread.area_m2
    bound = 2.0 * SLIDING_TOL * (nu / c + ref) + 1e-12
    err = np.abs(mu - ref)[sliding]
    assert np.all(err <= bound[sliding]), f"worst column off by {err.max():.3g} (bound {bound[sliding][err.argmax()]:.3g})"
    # The slid distance integrates the sliding speed (trapezoidal rule).
    steady = nu_prev > 0.0
    assert np.allclose(after["slid_m"][steady], (r_prev + 0.5 * h * (nu_prev + nu))[steady], rtol=1e-12, atol=1e-15)


def test_braking_friction_opposes_the_forward_sliding_of_the_tread(tire):
    """Braking: the tread slides forward over the road, so friction on it points back (x < 0), never sideways."""
    after, *_ = two_snapshots(tire, wheel_state(27.0, 0.1, 0.0, 2000.0, tire.rolling_radius_m))
    assert np.all(after["stress_x_Pa"] <= 0.0) and np.all(after["stress_y_Pa"] == 0.0)
    assert np.mean(after["stress_x_Pa"] < 0.0) > 0.9


def test_a_block_entering_the_footprint_starts_cold(tire):
    """After two revolutions every block reaching the leading edge has slid only this step (r = nu h)."""
    wheel = wheel_state(27.0, 0.1, 0.0, 2000.0, tire.rolling_radius_m)
    for t_settle in (0.15, 0.1501):  # a column enters every other step or so: one of two phases sees a row's
        after, r_prev, _, entered = two_snapshots(tire, wheel, t_settle)
        if entered.sum() >= tire.params.lattice.ny_tread:
            break
    assert tire.t > 2 * tire.params.lattice.circumference_m / 27.0 and entered.sum() >= tire.params.lattice.ny_tread
    h = tire.params.dt_s
    assert np.allclose(after["slid_m"][entered], h * after["sliding_speed_mps"][entered], rtol=1e-12, atol=1e-15)
    assert np.all(after["x_m"][entered] > 0.0)  # they enter at the leading edge


def test_a_wheel_that_hops_lands_on_the_cold_branch(tire):
    """A locked wheel slides metres on the hot branch; after one body step airborne every block
    touches down again with r = 0 (the flash heat of its asperities is gone within milliseconds)."""
    tire.reset()
    tire.synchronize(0.0, WheelState(10.0, 0.0, 0.0, 2000.0))
    tire.advance(0.1)
    assert tire.tread_snapshot()["slid_m"].min() > 0.5
    tire.synchronize(tire.t, WheelState(10.0, 0.0, 0.0, 0.0))
    tire.advance(tire.params.dt_s)
    tire.synchronize(tire.t, WheelState(10.0, 0.0, 0.0, 2000.0))
    tire.advance(tire.params.dt_s)
    snap = tire.tread_snapshot()
    assert len(snap["slid_m"]) > 0
    assert np.allclose(snap["slid_m"], tire.params.dt_s * snap["sliding_speed_mps"], rtol=1e-12, atol=1e-15)
