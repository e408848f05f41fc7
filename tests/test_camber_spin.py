"""Camber, turn slip, the parking moment and the ABS target from the tire itself."""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mjtire.params import FootprintParams, TireParams
from mjtire.rig import steady_state, wheel_state
from mjtire.tire import Tire, WheelState

ROOT = Path(__file__).resolve().parent.parent
SCEN = ROOT / "scenarios"
R = TireParams().lattice.radius_m


def _rolling(camber_deg, angle_deg=0.0, load=3000.0, v=20.0, n=300, params=None):
    """Mean fy, mz, fx over the last 100 ms of a free-rolling cambered wheel, and the tire."""
    t = Tire(params or TireParams())
    w = wheel_state(v, 0.0, math.radians(angle_deg), load, R, camber_rad=math.radians(camber_deg))
    rows = []
    for _ in range(n):
        t.synchronize(t.t, w)
        f = t.advance(1e-3)
        rows.append((f.fy_N, f.mz_Nm, f.fx_N))
    return np.mean(rows[-100:], axis=0), t


def test_mirrored_camber_mirrors_the_lateral_force_and_the_moment():
    (fy_p, mz_p, fx_p), _ = _rolling(4.0, 1.0)
    (fy_m, mz_m, fx_m), _ = _rolling(-4.0, -1.0)
    assert fy_m == pytest.approx(-fy_p, rel=1e-9)
    assert mz_m == pytest.approx(-mz_p, rel=1e-9)
    assert fx_m == pytest.approx(fx_p, rel=1e-9)  # the spin's drag does not change sign


def test_camber_thrust_points_to_the_lean_and_the_load_shifts_to_it():
    """Leaning left (camber > 0): the camber spin -Omega sin(camber) pushes the rim to the left
    (Fy > 0 on the rim), and the rows on the left carry more load, by the rigid-rim picture of
    `FootprintParams.camber_load_transfer`: row loads go as 1 + c k_r sin(camber) y / F_N."""
    (fy, mz, fx), t = _rolling(3.0)
    assert fy > 0.05 * 3000.0
    snap = t.tread_snapshot()
    rows = np.unique(snap["row"])
    load = np.array([snap["pressure_Pa"][snap["row"] == r].sum() for r in rows])
    y = t.footprint.row_y_m[rows]
    assert np.all(np.diff(load) > 0)  # rows ordered from the right (y < 0) to the left
    p = t.params
    slope = p.footprint.camber_load_transfer * math.sin(math.radians(3.0)) * p.radial_stiffness_N_per_m / 3000.0
    fit = np.polyfit(y, load / load.mean(), 1)[0]
    assert fit == pytest.approx(slope, rel=0.05)
    # Without the load shift the thrust comes from the spin alone.
    no_shift = TireParams(footprint=FootprintParams(camber_load_transfer=0.0))
    (fy0, _, _), t0 = _rolling(3.0, params=no_shift)
    snap0 = t0.tread_snapshot()
    assert np.ptp([snap0["pressure_Pa"][snap0["row"] == r].sum() for r in np.unique(snap0["row"])]) < 1e-6 * 3000
    assert fy0 > 0


def test_turn_slip_gives_a_lateral_force_and_reverses_with_the_turn():
    a = steady_state(Tire(), 10.0, 0.0, 0.0, 3000.0, turn_slip_per_m=0.2)
    b = steady_state(Tire(), 10.0, 0.0, 0.0, 3000.0, turn_slip_per_m=-0.2)
    assert abs(a.fy_N) > 30.0 and abs(a.mz_Nm) > 1.0
    assert b.fy_N == pytest.approx(-a.fy_N, rel=1e-6, abs=1e-6)
    assert b.mz_Nm == pytest.approx(-a.mz_Nm, rel=1e-6, abs=1e-6)


def test_turn_slip_and_camber_spin_at_zero_speed_stay_finite():
    """A wheel yawing fast at standstill, and one slowly creeping with camber: no division by
    the speed anywhere; the moment stays below the rigid footprint's sliding bore torque."""
    from mjtire.parking import rigid_bore_torque_Nm

    t = Tire()
    for spin in (5.0, 0.0):
        t.reset()
        t.synchronize(0.0, WheelState(0.0, 0.0, 0.0, 3000.0, spin_radps=spin, camber_rad=math.radians(5.0)))
        f = [t.advance(1e-3) for _ in range(150)]
        assert all(np.isfinite([x.fx_N, x.fy_N, x.mz_Nm]).all() for x in f)
    t.reset()
    t.synchronize(0.0, WheelState(0.0, 0.0, 0.0, 3000.0, spin_radps=5.0))
    mz = np.array([t.advance(1e-3).mz_Nm for _ in range(150)])
    assert np.all(np.abs(mz) < 1.2 * rigid_bore_torque_Nm(t, 3000.0, 5.0, slid_m=0.0))
    creep = wheel_state(1e-4, 0.0, 0.0, 3000.0, R, camber_rad=math.radians(5.0), turn_slip_per_m=2.0)
    t.reset()
    t.synchronize(0.0, creep)
    assert all(np.isfinite(t.advance(1e-3).mz_Nm) for _ in range(50))


def test_the_parking_moment_builds_with_the_steer_angle_and_saturates_at_the_rigid_footprint():
    """The bore torque of a rigid uniform-pressure footprint turning at omega on the road:
    M = p int mu(omega r) r dA (hot branch once the footprint has slid past D); the lattice's
    moment rises from zero with the footprint's torsional stiffness and ends there."""
    from mjtire.parking import ParkingSpec, run_parking

    spec = ParkingSpec(TireParams(), 4000.0, math.radians(20.0), math.radians(6.0), 1e-3)
    rows, s = run_parking(spec)
    steer, bore = rows[:, 1], rows[:, 3]
    assert s["bore_torque_Nm"] == pytest.approx(s["rigid_bore_torque_Nm"], rel=0.03)
    early = steer < 0.5
    assert np.all(np.diff(bore[early]) > 0)
    assert s["torsional_stiffness_Nm_per_rad"] > 0
    assert np.max(bore) < 1.3 * s["rigid_bore_torque_Nm"]  # the cold branch's overshoot while slid < D
    assert s["sliding_fraction_end"] > 0.9


@pytest.mark.slow
def test_the_abs_auto_target_is_the_rigs_peak_within_one_sweep_step():
    """target_slip = "auto" (the quick sweep of mjtire.slip_target) against a mu-slip curve on the rig
    with the default settling criterion and half the step, at the quarter car's static load."""
    from mjtire.slip_target import optimum_slip

    params = TireParams()
    load, v = 360.0 * 9.81, 27.0
    auto = optimum_slip(params, load, v)
    tire = Tire(params)
    slips = np.arange(0.0, 0.0601, 0.0025)
    mu = [steady_state(tire, v, s, 0.0, load).mu_x for s in slips]
    s_rig = float(slips[int(np.argmax(mu))])
    assert abs(auto - s_rig) <= 0.005 + 1e-12
    assert 0.01 < auto < 0.06


def test_abs_auto_is_resolved_before_the_first_decision():
    from mjtire.abs import AbsError, AbsMeasurement, KnownSlipAbs
    from mjtire.vehicle import set_auto_target

    c = KnownSlipAbs(target_slip=None, physics_dt_s=0.001)
    with pytest.raises(AbsError, match="auto"):
        c.update(0.0, AbsMeasurement(0.0, 0.0, 80.0))
    assert set_auto_target(KnownSlipAbs(0.05), TireParams(), 3000.0, 20.0) is None  # a fixed target stays


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mjtire.cli", *args], capture_output=True, text=True, cwd=ROOT)


@pytest.mark.parametrize("scenario, override, field", [
    ("camber.toml", "sweep.camber_deg=[0.0, 31.0]", "sweep.camber_deg[1]"),
    ("turn_slip.toml", "sweep.turn_slip_per_m=12.0", "sweep.turn_slip_per_m"),
    ("camber.toml", "footprint.pressure_Pa=-1e5", "footprint.pressure_Pa"),
    ("camber.toml", "footprint.camber_load_transfer=3.0", "footprint.camber_load_transfer"),
    ("parking.toml", "parking.steer_max_deg=120.0", "parking.steer_max_deg"),
    ("abs_known_slip.toml", "abs.target_slip='best'", "abs.target_slip"),
])
def test_bad_camber_spin_and_abs_input_exits_2_naming_the_field(tmp_path, scenario, override, field):
    verb = "sweep" if scenario in ("camber.toml", "turn_slip.toml") else "run"
    r = _cli(verb, str(SCEN / scenario), "--out", str(tmp_path / "o"), "--set", override)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in r.stderr
