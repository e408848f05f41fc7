"""Friction that knows the contact pressure: branches over pressure, each tread column at its own."""
import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mjtire.friction import Branches, FrictionLaw, compound_path, load_branches
from mjtire.params import FootprintParams, FrictionParams, ParameterError, TireParams
from mjtire.tire import Tire, WheelState

ROOT = Path(__file__).resolve().parent.parent
R = TireParams().lattice.radius_m

# Sums over the first 60 ms (1 ms steps) of fx, fy, mz and road fx of the default tire, taken
# with the code before the friction learnt pressure (main at 6e5e23e), as float.hex.  A law
# independent of pressure (the default compound's file, without a p_Pa column) takes the old
# code path; bit for bit only within one compile of the kernels: fastmath's reassociation lets
# numba's code generation order the sums differently from one compile to the next (two fresh
# compiles of main at 6e5e23e differed by 4e-10 N in fx and 5e-4 N m in the parking Mz), so the
# pins hold to 1e-6 (1 mN on forces that vanish by symmetry) and the bit-for-bit checks compare
# two runs of one build below.  "corner" and "spin" are retaken at 4339661, whose tread step
# predicts the cold weight with the guessed speed (fy -0.55 %, mz -1.9 % in this 60 ms transient);
# the stuck "brake" and "park" did not move.
BEFORE = {
    "brake": ("-0x1.04caf5b87c161p+15", "0x0.0p+0", "-0x1.1e45ec0000001p-43", "-0x1.c736b9dcc22f7p+14"),
    "corner": ("0x0.0p+0", "-0x1.2eb06f9eefd51p+17", "0x1.8ac0cb00da2ecp+10", "0x0.0p+0"),
    "spin": ("-0x1.f0928aab37627p+14", "-0x1.76e3c97cbf397p+16", "0x1.244dd5ef9df23p+10", "-0x1.f40e8bd981c37p+14"),
    "park": ("-0x1.5bbce03ec92c3p-18", "-0x1.5a8e138f9c46ap-7", "-0x1.668600539c34dp+12", "0x1.69d6eae826666p-20"),
}
CASES = {
    "brake": (TireParams(), lambda t: WheelState(27.0, 0.0, 27.0 * (1 - 0.08 * min(t / 0.2, 1)) / R, 2000.0)),
    "corner": (TireParams(), lambda t: WheelState(27.0 * math.cos(0.05), 27.0 * math.sin(0.05),
                                                  27.0 * math.cos(0.05) / R, 3000.0, camber_rad=0.0)),
    "spin": (TireParams(footprint=FootprintParams(shape="ellipse")),
             lambda t: WheelState(10.0, 0.3, 9.9 / R, 3000.0, spin_radps=0.8)),
    "park": (TireParams(), lambda t: WheelState(0.0, 0.0, 0.0, 3000.0, spin_radps=0.5, camber_rad=0.0)),
}


def _run(params, wheel, n=60, dt=1e-3):
    t = Tire(params)
    rows = []
    for i in range(n):
        t.synchronize(i * dt, wheel(i * dt))
        f = t.advance(dt)
        rows.append((f.fx_N, f.fy_N, f.mz_Nm, f.road_fx_N))
    return np.array(rows)


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_pressure_independent_law_gives_the_forces_of_before(name):
    params, wheel = CASES[name]
    sums = _run(params, wheel).sum(axis=0)
    # abs: the round-off of forces that vanish by symmetry (the parking fx, fy).
    assert sums == pytest.approx([float.fromhex(x) for x in BEFORE[name]], rel=1e-6, abs=1e-3)


def test_camber_and_spin_zero_are_the_wheel_without_them_bit_for_bit():
    plain = _run(TireParams(), lambda t: WheelState(27.0, 0.5, 26.0 / R, 3000.0), n=40)
    zero = _run(TireParams(), lambda t: WheelState(27.0, 0.5, 26.0 / R, 3000.0, spin_radps=0.0, camber_rad=0.0), n=40)
    assert np.array_equal(plain, zero)


def _pressure_csv(path, branches: Branches, pressures, scale=None, D=None):
    """`branches` (no pressure) written in the pressure form, times scale[i] at pressure i."""
    n = len(pressures)
    scale = np.ones(n) if scale is None else np.asarray(scale, float)
    cold = np.stack([branches.mu_cold * s for s in scale], axis=1)
    hot = np.stack([branches.mu_hot * s for s in scale], axis=1)
    b = dataclasses.replace(branches, mu_cold=cold, mu_hot=hot, pressures_Pa=np.asarray(pressures, float),
                            D_at_p_m=None if D is None else np.asarray(D, float))
    b.to_csv(path)
    return path


def test_the_pressure_form_round_trips_and_equal_tables_mean_independent_of_pressure(tmp_path):
    base = load_branches(compound_path("passenger"))
    path = _pressure_csv(tmp_path / "p.csv", base, [0.1e6, 0.3e6, 1.0e6], [1.1, 1.0, 0.9], [0.01, 0.008, 0.005])
    b = load_branches(path)
    assert b.mu_cold.shape == (len(base.temperatures_C), 3, len(base.log10_v))
    assert np.allclose(b.mu_cold[:, 0], 1.1 * base.mu_cold, atol=2e-6)
    assert np.allclose(b.mu_hot[:, 2], 0.9 * base.mu_hot, atol=2e-6)
    assert np.array_equal(b.D_at_p_m, [0.01, 0.008, 0.005])
    # The same table at every pressure: the law independent of pressure, bit for bit.
    old_csv = tmp_path / "old.csv"
    base.to_csv(old_csv)
    same = _pressure_csv(tmp_path / "same.csv", load_branches(old_csv), [0.1e6, 0.3e6, 1.0e6])
    p = FrictionParams(temperature_C=80.0)
    flat = FrictionLaw.from_branches(load_branches(same), p)
    old = FrictionLaw.from_branches(load_branches(old_csv), p)
    assert flat.p_tables is None and np.array_equal(flat.table, old.table) and flat.r0_m == old.r0_m
    params = TireParams()
    a = _run(dataclasses.replace(params, friction=dataclasses.replace(params.friction, branches_csv=str(old_csv))),
             CASES["brake"][1], n=30)
    c = _run(dataclasses.replace(params, friction=dataclasses.replace(params.friction, branches_csv=str(same))),
             CASES["brake"][1], n=30)
    assert np.array_equal(a, c)


def test_the_law_over_pressure_interpolates_smoothly_in_log_p():
    """Between the file's pressures the law follows PCHIP in ln p (resampled onto a uniform ln p
    grid, linear between its nodes): at a file's pressure it is the file's own law to the
    resampling's accuracy, and it moves with the pressure without jumps."""
    law = FrictionLaw.from_params(FrictionParams(compound="passenger_p"), 1e5)
    v = np.logspace(-3, 1, 30)
    b = load_branches(compound_path("passenger_p"))
    node = FrictionLaw.from_branches(dataclasses.replace(b, mu_cold=b.mu_cold[:, 1], mu_hot=b.mu_hot[:, 1],
                                                         pressures_Pa=None, D_at_p_m=None,
                                                         D_m=float(b.D_at_p_m[1])), FrictionParams())
    assert np.allclose(law.mu(v, np.inf, 1e5), node.mu(v, np.inf), rtol=3e-3)
    ps = np.exp(np.linspace(math.log(1e5), math.log(2e5), 41))
    peaks = np.array([law.mu(v, np.inf, p).max() for p in ps])
    assert np.all(np.abs(np.diff(peaks)) < 0.02)  # no jumps (the nodes are 0.17 apart in mu here)
    assert law.mu(v, np.inf, 1e5).max() > law.mu(v, np.inf, 2e5).max() + 0.1
    # Outside the table's pressures the end tables hold.
    assert np.array_equal(law.mu(v, np.inf, 1e3), law.mu(v, np.inf, 5e4))


def test_theory_branches_fall_with_the_nominal_pressure():
    """mu_cold = 1/2 int dq q^3 C P(q) Lambda(q) / ((1 - nu^2) sigma0), with P = erf(1 / (2 sqrt G)) and
    G = G1 / sigma0^2 (G1 independent of sigma0 at T_q = T0).  So P / sigma0 = erf(a sigma0) / sigma0
    with a = 1 / (2 sqrt G1) > 0, and erf(x) / x falls strictly with x: every q contributes less
    at the higher pressure (Lambda >= 0, since Im E(-w) = -Im E(w) makes cos(phi) Im E(q v cos phi)
    >= 0), so mu_cold(v, 0.5 MPa) < mu_cold(v, 0.1 MPa) at every speed.  At low pressure P grows as
    sigma0 and mu_cold is nearly independent of it; the fall grows with sigma0."""
    from mjtire.theory import FrictionTheory, passenger_asphalt, passenger_tread

    v = np.logspace(-6, 1, 8)
    lo = FrictionTheory(passenger_asphalt(), passenger_tread(), 0.1e6, n_q=60, n_phi=12).mu_cold(v, 80.0)
    hi = FrictionTheory(passenger_asphalt(), passenger_tread(), 0.5e6, n_q=60, n_phi=12).mu_cold(v, 80.0)
    assert np.all(hi < lo)
    assert np.all(lo - hi > 1e-3 * lo)


def test_shipped_branches_over_pressure_come_from_the_theory_at_each_pressure():
    b = load_branches(compound_path("passenger_p"))
    flat = load_branches(compound_path("passenger"))
    assert list(b.pressures_Pa) == [0.05e6, 0.1e6, 0.2e6, 0.3e6, 0.5e6, 0.7e6, 1.0e6]
    i3 = list(b.pressures_Pa).index(0.3e6)
    # The default compound is the same theory at 0.3 MPa.
    assert np.array_equal(b.mu_cold[:, i3], flat.mu_cold) and np.array_equal(b.mu_hot[:, i3], flat.mu_hot)
    assert b.D_at_p_m[i3] == pytest.approx(flat.D_m)
    assert np.all(np.diff(b.D_at_p_m) <= 0)  # D shrinks with pressure
    assert np.all(b.mu_cold[:, 0] >= b.mu_cold[:, -1])  # the test above, on the shipped table


def test_each_column_evaluates_the_law_at_its_own_pressure():
    """A locked wheel on a footprint whose pressure rises towards the inlet (inlet_gradient): every
    sliding column's friction stress over its pressure is the law at that column's pressure, slid
    distance and sliding speed (not the footprint's mean)."""
    fp = FootprintParams(shape="rectangle", pressure_Pa=1.5e5, inlet_gradient=0.6)
    t = Tire(TireParams(friction=FrictionParams(compound="passenger_p"), footprint=fp))
    t.synchronize(0.0, WheelState(10.0, 0.0, 0.0, 3000.0))
    t.advance(0.05)
    snap = t.tread_snapshot()
    p = snap["pressure_Pa"]
    assert p.max() > 2.5 * p.min()
    mu_seen = np.hypot(snap["stress_x_Pa"], snap["stress_y_Pa"]) / p
    law = t.friction
    expect = np.array([law.mu(nu, r, pk) for nu, r, pk in zip(snap["sliding_speed_mps"], snap["slid_m"], p)])
    at_mean = np.array([law.mu(nu, r) for nu, r in zip(snap["sliding_speed_mps"], snap["slid_m"])])
    sliding = snap["sliding_speed_mps"] > 1.0
    assert sliding.sum() > 50
    assert np.allclose(mu_seen[sliding], expect[sliding], rtol=3e-3)
    assert np.max(np.abs(at_mean[sliding] / expect[sliding] - 1)) > 0.05


def test_a_locked_wheel_slides_on_the_hot_branch_of_its_footprint_pressure():
    mus = {}
    for p in (0.1e6, 0.4e6):
        t = Tire(TireParams(friction=FrictionParams(compound="passenger_p"), footprint=FootprintParams(pressure_Pa=p)))
        t.synchronize(0.0, WheelState(10.0, 0.0, 0.0, 3000.0))
        mu = np.mean([-t.advance(1e-3).road_fx_N / 3000.0 for _ in range(80)][40:])
        mus[p] = mu
        assert mu == pytest.approx(t.friction.mu(10.0, np.inf, p), rel=0.02)
    assert mus[0.1e6] > mus[0.4e6] + 0.03


def _bad_branches(tmp_path, text, name="bad.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("body, problem", [
    ("T_C,p_Pa,v_mps,mu_cold,mu_hot\n80,1e5,0.01,1,1\n80,1e5,0.1,1,0.9\n80,3e5,0.01,1,1\n", "not a full grid"),
    ("T_C,p_Pa,v_mps,mu_cold,mu_hot\n80,-1e5,0.01,1,1\n80,-1e5,0.1,1,0.9\n", "p_Pa must be > 0"),
    ("# D_m_at_p_Pa = 100000.0:0.01\nT_C,p_Pa,v_mps,mu_cold,mu_hot\n80,1e5,0.01,1,1\n80,1e5,0.1,1,0.9\n"
     "80,3e5,0.01,1,1\n80,3e5,0.1,1,0.8\n", "missing 300000"),
])
def test_a_bad_pressure_table_names_the_file(tmp_path, body, problem):
    path = _bad_branches(tmp_path, body)
    with pytest.raises(ParameterError) as exc:
        load_branches(path)
    assert exc.value.field == "friction.branches_csv" and problem in str(exc.value)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mjtire.cli", *args], capture_output=True, text=True, cwd=ROOT)


def test_bad_pressure_input_exits_2_with_one_line(tmp_path):
    csv = _bad_branches(tmp_path, "T_C,p_Pa,v_mps,mu_cold,mu_hot\n80,1e5,0.01,1,1\n80,1e5,0.1,1,0.9\n"
                                  "90,1e5,0.01,1,1\n90,1e5,0.1,1,0.9\n90,3e5,0.01,1,1\n90,3e5,0.1,1,0.8\n")
    r = _cli("sweep", str(ROOT / "scenarios" / "load_curve_p0100.toml"), "--out", str(tmp_path / "o"),
             "--set", f"friction.branches_csv='{csv}'")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "friction.branches_csv" in lines[0] and "not a full grid" in lines[0]
    spec = (ROOT / "scenarios" / "theory_passenger_p.toml").read_text().replace(
        "pressures_Pa = [0.05e6,", "pressures_Pa = [-0.05e6,")
    (tmp_path / "spec.toml").write_text(spec)
    r = _cli("branches", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "b.csv"))
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "conditions.pressures_Pa" in lines[0]
    assert not (tmp_path / "b.csv").exists()
