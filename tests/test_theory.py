"""Tests of mjtire.theory (Persson's rubber friction theory)."""
import math
import os

import numpy as np
import pytest

from mjtire.friction import load_branches
from mjtire.theory import (
    FrictionTheory,
    SelfAffineRoughness,
    SingleBlockParams,
    TabulatedModulus,
    WLFShift,
    from_profile_2d,
    passenger_asphalt,
    passenger_tread,
    single_block_check,
)
from mjtire.theory.cli import branches_main
from mjtire.theory.contact import G_of_q, P_of_q, make_grid, spectral_integrals
from mjtire.theory.roughness import convert_1d_to_2d
from mjtire.theory.transient import constant_speed_history

HERE = os.path.dirname(__file__)
ROOT = os.path.dirname(HERE)
SIGMA0 = 0.3e6


@pytest.fixture(scope="module")
def theory():
    return FrictionTheory(passenger_asphalt(), passenger_tread(), SIGMA0, n_q=60, n_phi=12)


def _constant_modulus(E_Pa, loss_Pa=0.0):
    w = np.logspace(-30, 30, 7)
    return TabulatedModulus(tuple(w), (E_Pa,) * 7, (loss_Pa,) * 7, WLFShift(-40.0))


def test_elastic_modulus_gives_zero_friction():
    th = FrictionTheory(passenger_asphalt(), _constant_modulus(10e6, 0.0), SIGMA0, n_q=40, n_phi=8, D_m=5e-3)
    assert np.all(th.mu_cold([1e-6, 1e-2, 1.0], 60.0) == 0.0)
    assert th.hot_state(1.0, 60.0)[0] == 0.0


def test_contact_area_starts_at_one_and_falls(theory):
    mu, lam, P = theory.contact(0.01, 60.0)
    assert P[0] == 1.0
    assert np.all(np.diff(P) <= 1e-12)
    assert P[-1] < 0.2


def test_G_constant_modulus_closed_form():
    H, q0, q1, E0 = 0.8, 1e3, 1e6, 5e6
    r = SelfAffineRoughness(H, 0.3e-3, q0, q1)
    g = make_grid(r, 800, 8)
    m = _constant_modulus(E0).table()
    lam, psi = spectral_integrals(g, m, 0.1, 0.0)
    assert np.allclose(psi, 2 * math.pi * E0 ** 2, rtol=1e-12)
    G = G_of_q(g, psi, SIGMA0)
    exact = (1 / 8) * 2 * math.pi * (E0 / (0.75 * SIGMA0)) ** 2 * r.C0 * q0 ** (2 * H + 2) \
        * (g.q ** (2 - 2 * H) - q0 ** (2 - 2 * H)) / (2 - 2 * H)
    assert np.allclose(G[1:], exact[1:], rtol=2e-3)
    P = P_of_q(G)
    assert P[0] == 1.0 and np.all(np.diff(P) < 0)


def test_cold_branch_shifts_by_wlf_factor(theory):
    shift = theory.modulus.shift
    v = np.logspace(-6, -1, 6)
    ratio = 10.0 ** (shift.log10_aT(80.0) - shift.log10_aT(60.0))
    mu80 = theory.mu_cold(v, 80.0)
    mu60 = theory.mu_cold(v * ratio, 60.0)
    assert np.allclose(mu80, mu60, rtol=2e-3)
    assert not np.allclose(mu80, theory.mu_cold(v, 60.0), rtol=2e-2)


def test_hot_below_cold_and_equal_at_low_speed(theory):
    # at the tire's 80 C the whole range 1e-8..50 m/s lies on the rubbery side of the
    # cold peak, where flash heating lowers friction
    v = np.logspace(-8, np.log10(50), 25)
    b = theory.branches(v, 80.0)
    assert np.all(b.mu_hot <= b.mu_cold + 1e-9)
    low = v < 1e-4
    assert np.allclose(b.mu_hot[low], b.mu_cold[low], rtol=5e-3)
    assert np.all(b.mu_hot[v > 1.0] < 0.9 * b.mu_cold[v > 1.0])
    assert np.all(b.dT_hot_K >= -1e-9)


def test_transient_flash_converges_to_hot_branch(theory):
    v = 0.3
    mu_hot, dT, _ = theory.hot_state(v, 60.0, tol_K=1e-3)
    t, x, mu, dTt = constant_speed_history(theory, v, 60.0, 1.5 * theory.D_m, 300)
    assert mu[0] > mu[-1]  # starts (nearly) cold, heats up
    assert abs(mu[-1] - mu_hot) < 0.01 * mu_hot
    assert abs(dTt[-1] - dT.max()) < 0.05 * dT.max() + 0.5


def test_branch_grids_converge():
    v = np.array([1e-5, 1e-2, 1.0, 20.0])
    # the shipped CSV's grid (n_q=120, n_phi=16, 12 k per decade) against a doubled one
    base = FrictionTheory(passenger_asphalt(), passenger_tread(), SIGMA0, n_q=120, n_phi=16, D_m=6e-3)
    fine = FrictionTheory(passenger_asphalt(), passenger_tread(), SIGMA0, n_q=240, n_phi=32, D_m=6e-3,
                          k_per_decade=24)
    bc, bf = base.branches(v, 60.0), fine.branches(v, 60.0)
    assert np.allclose(bc.mu_cold, bf.mu_cold, rtol=2e-3)
    assert np.allclose(bc.mu_hot, bf.mu_hot, rtol=1e-2)


def test_transient_flash_stable_and_saturates_at_80C(theory):
    # strong heating (the tire's 80 C, 5 m/s): the implicit source must not overshoot;
    # T_q rises with slid distance and saturates at the hot branch's flash temperature
    v = 5.0
    mu_hot, dT, _ = theory.hot_state(v, 80.0, tol_K=1e-3)
    mu_cold = theory.mu_cold([v], 80.0)[0]
    t, x, mu, dTt = constant_speed_history(theory, v, 80.0, 1.5 * theory.D_m, 150)
    assert mu[0] > mu_hot + 0.5 * (mu_cold - mu_hot)  # starts near the cold branch
    assert np.all(dTt[x < 0.5 * theory.D_m][1:] >= dTt[x < 0.5 * theory.D_m][:-1])
    assert dTt.max() < 1.1 * dT.max()
    assert abs(mu[-1] - mu_hot) < 0.01 * mu_hot
    assert abs(dTt[-1] - dT.max()) < 0.02 * dT.max()


def test_single_block_converges_in_time_and_agrees_with_law(theory):
    slips = (0.005, 0.05, 0.09)
    # at the tire's 80 C (at 60 C the default compound's friction peak sits at 0.02 m/s);
    # at s = 0.05 and 0.09 the block breaks loose (slip event) once flash heating weakens friction
    r1 = single_block_check(theory, SingleBlockParams(T0_C=80.0, n_steps=300, slips=slips))
    r2 = single_block_check(theory, SingleBlockParams(T0_C=80.0, n_steps=600, slips=slips))
    assert np.allclose(r1.mu_full, r2.mu_full, rtol=0.02, atol=0.005)
    assert np.allclose(r1.mu_law, r2.mu_law, rtol=0.02, atol=0.005)
    # small slip: the block barely slides, both laws give the same friction
    assert abs(r2.mu_full[0] - r2.mu_law[0]) < 1e-3
    assert r2.max_abs_difference < 0.15
    assert r2.mu_full[1] > r2.mu_full[0] and r2.mu_full[1] > r2.mu_full[2]  # peak near s = 0.05
    # no runaway: the slip event's flash temperature stays bounded and T_q relaxes after it
    for dT in r2.dT_full:
        assert np.all(np.isfinite(dT)) and dT.max() < 400.0
        j = int(np.argmax(dT))
        assert dT.max() < 1.0 or j + 3 >= dT.size or np.all(np.diff(dT[j:j + 4]) < 0)


def test_single_block_rejects_negative_damping(theory):
    with pytest.raises(ValueError, match="eta_Pa_s_per_m"):
        single_block_check(theory, SingleBlockParams(eta_Pa_s_per_m=-1.0, slips=(0.01,)))


def test_1d_to_2d_conversion_power_law():
    H = 0.8
    q = np.geomspace(1e3, 1e7, 300)
    C = convert_1d_to_2d(q, q ** (-(2 * H + 1)))
    exact = 1.0 / (math.sqrt(math.pi) * math.gamma(H + 0.5) / math.gamma(H + 1))
    assert np.allclose((C / q ** (-(2 * H + 2)))[20:200], exact, rtol=2e-3)


def test_2d_periodogram_keeps_rms():
    rng = np.random.default_rng(1)
    h = rng.normal(size=(128, 128)) * 1e-4
    t = from_profile_2d(h, 1e-4, per_decade=40)
    # Parseval: sum over the discrete q grid of C * (2 pi / L)^2 equals var(h); check the binned integral loosely
    hr = t.h_rms()
    assert 0.7 * h.std() < hr < 1.3 * h.std()


def _rows(b):
    """Columns T_C, v_mps, mu_cold, mu_hot of a loaded branches file."""
    return np.vstack([np.column_stack([np.full(len(b.log10_v), T), 10 ** b.log10_v, b.mu_cold[i], b.mu_hot[i]])
                      for i, T in enumerate(b.temperatures_C)])


def test_branches_cli_writes_contract_csv(tmp_path):
    spec = open(os.path.join(ROOT, "scenarios", "theory_passenger.toml")).read()
    spec = spec.replace("temperatures_C = [60.0, 70.0, 80.0, 90.0, 100.0]", "temperatures_C = [60.0, 80.0]")
    spec = spec.replace("n_v = 60", "n_v = 12").replace("n_q = 120", "n_q = 50").replace("n_phi = 16", "n_phi = 8")
    p = tmp_path / "s.toml"
    p.write_text(spec)
    out = tmp_path / "b.csv"
    assert branches_main(str(p), str(out)) == 0
    b = load_branches(out)  # the tire's own reader accepts it
    a = _rows(b)
    assert b.D_m > 0 and b.T_ref_C == 20.0
    assert open(out).read().count("T_C,v_mps,mu_cold,mu_hot") == 1
    assert set(a[:, 0]) == {60.0, 80.0}
    for T in (60.0, 80.0):
        b = a[a[:, 0] == T]
        assert np.all(np.diff(b[:, 1]) > 0) and b[0, 1] <= 1e-8 * 1.0001 and b[-1, 1] >= 50 * 0.9999
        _assert_hot_below_cold_on_rubbery_side(b)


@pytest.mark.parametrize("edit, field", [
    (("H = 0.7", "H = 1.5"), "road.H"),
    (("pressure_Pa = 0.3e6", "pressure_Pa = -1"), "conditions.pressure_Pa"),
    (("temperatures_C = [60.0, 70.0, 80.0, 90.0, 100.0]", "temperatures_C = []"), "conditions.temperatures_C"),
    (("kind = \"arrhenius\"", "kind = \"vft\""), "compound.shift.kind"),
    (("[road]", "[roads]"), "road"),
    (("n_v = 60", "n_v = \"many\""), "conditions.n_v"),
])
def test_branches_cli_bad_spec(tmp_path, capsys, edit, field):
    spec = open(os.path.join(ROOT, "scenarios", "theory_passenger.toml")).read().replace(*edit)
    p = tmp_path / "bad.toml"
    p.write_text(spec)
    out = tmp_path / "b.csv"
    assert branches_main(str(p), str(out)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {field}: ")
    assert not out.exists()


def test_branches_cli_missing_and_broken_file(tmp_path, capsys):
    assert branches_main(str(tmp_path / "nope.toml"), str(tmp_path / "o.csv")) == 2
    p = tmp_path / "broken.toml"
    p.write_text("[road\nH = ")
    assert branches_main(str(p), str(tmp_path / "o.csv")) == 2
    lines = capsys.readouterr().err.strip().split("\n")
    assert len(lines) == 2 and all(l.startswith("error: spec: ") for l in lines)


def _assert_hot_below_cold_on_rubbery_side(b):
    """Rows (T, v, cold, hot) of one temperature: hot <= cold up to the cold maximum.
    Beyond it (the glassy side, reached above ~30 m/s at 60 C) flash heating moves the
    rubber back towards its loss peak and may raise friction: physics, not a bug."""
    k = int(np.argmax(b[:, 2]))
    assert np.all(b[: k + 1, 3] <= b[: k + 1, 2] + 1e-6)


def test_shipped_csv_matches_contract():
    b = load_branches(os.path.join(ROOT, "mjtire", "data", "theory", "passenger_asphalt.csv"))
    a = _rows(b)
    assert 1e-3 <= b.D_m <= 1e-2
    assert sorted(set(a[:, 0])) == [60.0, 70.0, 80.0, 90.0, 100.0]
    for T in set(a[:, 0]):
        _assert_hot_below_cold_on_rubbery_side(a[a[:, 0] == T])
    b80 = a[a[:, 0] == 80.0]
    v, cold, hot = b80[:, 1], b80[:, 2], b80[:, 3]
    assert 0.01 < v[np.argmax(hot)] < 0.1 and 1.0 < hot.max() < 1.2  # MODEL.md: ~1.1 near 0.03 m/s
    low = v < 1e-3
    assert np.allclose(hot[low], cold[low], rtol=0.02)


def test_wlf_arrhenius_shift_is_wlf_below_the_crossover_and_smooth_across_it():
    """WLFArrheniusShift: WLF up to T_cross, then Arrhenius with the activation energy that keeps
    value and slope continuous (one-sided differences agree to the step's order), steeper there
    than WLF, which flattens towards -C1."""
    from mjtire.theory.modulus import WLFArrheniusShift

    s, wlf = WLFArrheniusShift(-36.4, 63.6), WLFShift(-36.4)
    T = np.array([-30.0, 0.0, 63.6])
    assert np.allclose(s.log10_aT(T), wlf.log10_aT(T), rtol=0, atol=1e-12)
    h, x = 1e-3, 63.6
    left = (s.log10_aT(x) - s.log10_aT(x - h)) / h
    right = (s.log10_aT(x + h) - s.log10_aT(x)) / h
    assert right == pytest.approx(left, rel=1e-3)
    assert s.log10_aT(x + 1e-6) == pytest.approx(s.log10_aT(x), abs=1e-6)
    # Arrhenius: ln a_T linear in 1/T above the crossover, with Ea / R as its slope
    TK = np.array([100.0, 200.0, 300.0]) + 273.15
    slope = np.diff(s.log10_aT(TK - 273.15) * math.log(10.0)) / np.diff(1.0 / TK)
    assert np.allclose(slope, s.Ea_J_per_mol / 8.314462618, rtol=1e-9)
    assert s.log10_aT(250.0) < wlf.log10_aT(250.0) - 1.0  # WLF nearly stops shifting there (-C1 = -17.44)
    with pytest.raises(ValueError, match="T_cross_C"):
        WLFArrheniusShift(20.0, 10.0).validate()


def test_the_heat_models_compound_grips_less_as_its_tread_overheats():
    """passenger_wide (the heat model's compound, WLF-Arrhenius): at the sliding speeds of a
    locked wheel its hot branch falls as the tread heats past the tire's 80 C, so a flat spot
    at 250 C grips less than the tire did cold; below 80 C the rubber nears its glass
    transition at those frequencies."""
    from mjtire.friction import compound_path

    b = load_branches(compound_path("passenger_wide"))
    assert b.temperatures_C[0] == -10.0 and b.temperatures_C[-1] == 300.0
    lv = np.log10([1.0, 3.0, 10.0])

    def hot(T):
        k = int(np.argmin(abs(b.temperatures_C - T)))
        return np.interp(lv, b.log10_v, b.mu_hot[k])
    assert np.all(np.diff([hot(T) for T in (80.0, 140.0, 200.0, 250.0, 300.0)], axis=0)[1:] < 0)
    assert np.all(hot(250.0) < 0.8 * hot(80.0))


def test_passenger_wide_is_what_its_spec_gives(tmp_path):
    """The shipped heat-model compound comes from scenarios/theory_passenger_wide.toml (its
    "wlf_arrhenius" shift): two of its temperatures recomputed with the spec's own numerics."""
    from mjtire.friction import compound_path

    spec = open(os.path.join(ROOT, "scenarios", "theory_passenger_wide.toml")).read()
    start = spec.index("temperatures_C = [")
    spec = spec[:start] + "temperatures_C = [20.0, 250.0]" + spec[spec.index("]", start) + 1:]
    p, out = tmp_path / "s.toml", tmp_path / "b.csv"
    p.write_text(spec)
    assert branches_main(str(p), str(out)) == 0
    mine, shipped = _rows(load_branches(out)), _rows(load_branches(compound_path("passenger_wide")))
    shipped = shipped[np.isin(shipped[:, 0], (20.0, 250.0))]
    assert np.allclose(mine, shipped, rtol=1e-6, atol=1e-9)


def test_branches_cli_refuses_a_crossover_below_the_glass_transition(tmp_path, capsys):
    spec = open(os.path.join(ROOT, "scenarios", "theory_passenger_wide.toml")).read()
    p = tmp_path / "bad.toml"
    p.write_text(spec.replace("T_cross_C = 63.6", "T_cross_C = -40.0"))
    assert branches_main(str(p), str(tmp_path / "b.csv")) == 2
    assert capsys.readouterr().err.startswith("error: compound.shift.T_cross_C: must lie above")
