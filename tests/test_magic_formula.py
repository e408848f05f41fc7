"""The Magic Formula 6.1 evaluator, the .tir reader/writer and the coefficient fit.

The reference is a published MF 6.1 file (tests/data/published_mf61.tir: the
coefficients of MFeval's sample 255/55 R20 tire, source in its header).  No
forces computed from it are published, so the evaluator is checked against
(a) the MF 6.1 equations (Pacejka, Tire and Vehicle Dynamics, 3rd ed.,
section 4.3.2) written out again below, independently and for zero camber
at the nominal pressure only, at a few operating points, and (b) the
closed forms the file's coefficients define: slip and cornering stiffness
B C D, and the peak D of F_x0.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from mjtire.fit_mf import MFData, fit_mf61, residuals_by_load
from mjtire.magic_formula import MagicFormula
from mjtire.params import TireParams
from mjtire.tir import TirError, parse_tir, read_tir, write_tir
from mjtire.tir_export import build_tir

PUBLISHED = Path(__file__).parent / "data" / "published_mf61.tir"


@pytest.fixture(scope="module")
def pub():
    t = read_tir(PUBLISHED)
    return t.coefficients()


def _mf(B, C, D, E, x):
    return D * math.sin(C * math.atan(B * x - E * (B * x - math.atan(B * x))))


def reference_pure(p, Fz, kappa, alpha):
    """MF 6.1 pure slip at gamma = 0 and p = NOMPRES, scalar, from the book's equations."""
    Fz0 = p["FNOMIN"]
    R0 = p["UNLOADED_RADIUS"]
    dfz = (Fz - Fz0) / Fz0
    # F_x0 (4.E9-4.E18)
    kx = kappa + p["PHX1"] + p["PHX2"] * dfz
    Dx = (p["PDX1"] + p["PDX2"] * dfz) * Fz
    Ex = min((p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz ** 2) * (1 - p["PEX4"] * math.copysign(1, kx)), 1.0)
    Kx = Fz * (p["PKX1"] + p["PKX2"] * dfz) * math.exp(p["PKX3"] * dfz)
    Fx0 = _mf(Kx / (p["PCX1"] * Dx), p["PCX1"], Dx, Ex, kx) + Fz * (p["PVX1"] + p["PVX2"] * dfz)
    # F_y0 (4.E19-4.E30)
    ta = math.tan(alpha)
    Ky = p["PKY1"] * Fz0 * math.sin(p["PKY4"] * math.atan(Fz / (p["PKY2"] * Fz0)))
    SHy = p["PHY1"] + p["PHY2"] * dfz
    SVy = Fz * (p["PVY1"] + p["PVY2"] * dfz)
    ay = ta + SHy
    Dy = (p["PDY1"] + p["PDY2"] * dfz) * Fz
    Ey = min((p["PEY1"] + p["PEY2"] * dfz) * (1 - p["PEY3"] * math.copysign(1, ay)), 1.0)
    By = Ky / (p["PCY1"] * Dy)
    Fy0 = _mf(By, p["PCY1"], Dy, Ey, ay) + SVy
    # M_z0 (4.E31-4.E49)
    at = ta + p["QHZ1"] + p["QHZ2"] * dfz
    ar = ta + SHy + SVy / Ky
    Bt = p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz ** 2
    Ct = p["QCZ1"]
    Dt = Fz * (R0 / Fz0) * (p["QDZ1"] + p["QDZ2"] * dfz)
    Et = min((p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz ** 2)
             * (1 + p["QEZ4"] * (2 / math.pi) * math.atan(Bt * Ct * at)), 1.0)
    t0 = Dt * math.cos(Ct * math.atan(Bt * at - Et * (Bt * at - math.atan(Bt * at)))) * math.cos(alpha)
    Br = p["QBZ9"] + p["QBZ10"] * By * p["PCY1"]
    Dr = Fz * R0 * (p["QDZ6"] + p["QDZ7"] * dfz) * math.cos(alpha)
    Mz0 = -t0 * Fy0 + Dr * math.cos(math.atan(Br * ar))
    return Fx0, Fy0, Mz0, Kx, Ky


def reference_combined(p, Fz, kappa, alpha):
    """MF 6.1 combined F_x, F_y at gamma = 0, p = NOMPRES (4.E50-4.E67)."""
    Fx0, Fy0, _, _, _ = reference_pure(p, Fz, kappa, alpha)
    dfz = (Fz - p["FNOMIN"]) / p["FNOMIN"]
    ta = math.tan(alpha)

    def G(B, C, E, x, sh):
        g = lambda v: math.cos(C * math.atan(B * v - E * (B * v - math.atan(B * v))))  # noqa: E731
        return g(x) / g(sh)

    Bxa = p["RBX1"] * math.cos(math.atan(p["RBX2"] * kappa))
    Exa = min(p["REX1"] + p["REX2"] * dfz, 1.0)
    Fx = G(Bxa, p["RCX1"], Exa, ta + p["RHX1"], p["RHX1"]) * Fx0
    muy = p["PDY1"] + p["PDY2"] * dfz
    DVyk = muy * Fz * (p["RVY1"] + p["RVY2"] * dfz) * math.cos(math.atan(p["RVY4"] * ta))
    SVyk = DVyk * math.sin(p["RVY5"] * math.atan(p["RVY6"] * kappa))
    SHyk = p["RHY1"] + p["RHY2"] * dfz
    Byk = p["RBY1"] * math.cos(math.atan(p["RBY2"] * (ta - p["RBY3"])))
    Eyk = min(p["REY1"] + p["REY2"] * dfz, 1.0)
    Fy = G(Byk, p["RCY1"], Eyk, kappa + SHyk, SHyk) * Fy0 + SVyk
    return Fx, Fy


POINTS = [(3000.0, -0.1, math.radians(-2.0)), (6752.0, 0.05, math.radians(2.0)), (9000.0, 0.2, math.radians(8.0)),
          (5000.0, -0.02, math.radians(0.5)), (6752.0, 0.0, math.radians(-6.0))]


@pytest.mark.parametrize("Fz,kappa,alpha", POINTS)
def test_evaluator_matches_the_published_equations_on_a_published_tir(pub, Fz, kappa, alpha):
    mf = MagicFormula.from_tir(PUBLISHED)
    fx0, fy0, mz0, _, _ = reference_pure(pub, Fz, kappa, alpha)
    r = mf.evaluate(Fz, kappa, alpha, combined=False)
    assert float(r.fx_N) == pytest.approx(fx0, rel=1e-9, abs=1e-6)
    assert float(r.fy_N) == pytest.approx(fy0, rel=1e-9, abs=1e-6)
    assert float(r.mz_Nm) == pytest.approx(mz0, rel=1e-9, abs=1e-6)
    fx, fy = reference_combined(pub, Fz, kappa, alpha)
    rc = mf.evaluate(Fz, kappa, alpha)
    assert float(rc.fx_N) == pytest.approx(fx, rel=1e-9, abs=1e-6)
    assert float(rc.fy_N) == pytest.approx(fy, rel=1e-9, abs=1e-6)
    if kappa != 0.0 and alpha != 0.0:  # combined slip reduces both forces
        assert abs(float(rc.fx_N)) < abs(float(r.fx_N)) and abs(float(rc.fy_N)) < abs(float(r.fy_N))


def test_published_tir_closed_forms(pub):
    """At the nominal load: slope of F_x0 = PKX1 F_z0, of F_y0 = PKY1 F_z0 sin(PKY4 atan(1/PKY2)), peak = PDX1 F_z0."""
    mf = MagicFormula.from_tir(PUBLISHED)
    Fz0 = pub["FNOMIN"]
    assert float(mf.slip_stiffness(Fz0)) == pytest.approx(pub["PKX1"] * Fz0, rel=1e-12)
    Ky = abs(pub["PKY1"] * Fz0 * math.sin(pub["PKY4"] * math.atan(1 / pub["PKY2"])))
    assert float(mf.cornering_stiffness(Fz0)) == pytest.approx(Ky, rel=1e-12)
    # numerical slopes of the curves at the zero-shift point agree with B C D
    shx = pub["PHX1"]
    h = 1e-6
    fx = [mf.evaluate(Fz0, -shx + d, 0.0, combined=False).fx_N for d in (h, -h)]
    slope = (fx[0] - fx[1]) / (2 * h)
    assert float(slope) == pytest.approx(pub["PKX1"] * Fz0, rel=1e-4)
    k = np.linspace(0.0, 0.5, 20001)
    peak = np.max(mf.evaluate(Fz0, k, 0.0, combined=False).fx_N) - Fz0 * pub["PVX1"]
    assert peak == pytest.approx(pub["PDX1"] * Fz0, rel=1e-6)
    # ISO signs: braking (kappa < 0) gives F_x < 0, a positive slip angle F_y < 0 and an aligning M_z > 0
    r = mf.evaluate(Fz0, -0.1, math.radians(3.0), combined=False)
    assert r.fx_N < 0 and r.fy_N < 0 and r.mz_Nm > 0


def test_tir_round_trip_and_bad_files(tmp_path, pub):
    t = read_tir(PUBLISHED)
    write_tir(tmp_path / "copy.tir", t)
    assert read_tir(tmp_path / "copy.tir").coefficients() == pub
    built = build_tir({**pub, "FNOMIN": 4000.0}, TireParams(), speed_mps=27.0, inflation_Pa=2.2e5,
                      loads_N=(2000.0, 4000.0), slips=[-0.1, 0.3], angles_deg=[0.0, 12.0])
    write_tir(tmp_path / "built.tir", built)
    back = read_tir(tmp_path / "built.tir")
    for sec in ("MDI_HEADER", "UNITS", "MODEL", "DIMENSION", "OPERATING_CONDITIONS", "INERTIA", "VERTICAL",
                "LONGITUDINAL_COEFFICIENTS", "LATERAL_COEFFICIENTS", "ALIGNING_COEFFICIENTS", "SCALING_COEFFICIENTS"):
        assert back.sections[sec] == built.sections[sec]
    assert back.get("FITTYP") == 61 and back.get("PKX1") == pub["PKX1"]
    assert all(v == 1.0 for v in back.sections["SCALING_COEFFICIENTS"].values())
    with pytest.raises(TirError, match="no such file"):
        read_tir(tmp_path / "missing.tir")
    with pytest.raises(TirError, match=":3"):
        parse_tir("[MODEL]\nFITTYP = 61\nthis is not a tir line\n", "bad.tir")
    with pytest.raises(TirError, match="PKX1"):
        parse_tir("[LONGITUDINAL_COEFFICIENTS]\nPKX1 = abc\n", "bad.tir")
    with pytest.raises(TirError, match="FNOMIN"):
        MagicFormula.from_tir(parse_tir("[MODEL]\nFITTYP = 61\n[DIMENSION]\nUNLOADED_RADIUS = 0.3\n"))


def _known(pub):
    """The published tire without the terms a symmetric tire lacks (shifts, asymmetry, residual torque)."""
    c = dict(pub)
    for k in c:
        if k[:3] in ("PHX", "PVX", "PHY", "PVY", "QHZ", "RHX", "RHY", "RVY") or k.startswith("PP") or \
                k in ("PEY3", "QEZ4", "QDZ6", "QDZ7", "QBZ9", "QBZ10"):
            c[k] = 0.0
    return c


def _grid(mf, loads):
    s = np.array([-0.2, -0.1, -0.05, -0.02, -0.01, 0.0, 0.01, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.3])
    a = np.radians([0.5, 1, 2, 3, 4, 6, 8, 10, 12])
    F, K, A = [], [], []
    for L in loads:
        F += [L] * len(s) + [L] * len(a)
        K += list(-s) + [0.0] * len(a)
        A += [0.0] * len(s) + list(a)
        for al in np.radians([2.0, 4.0, 8.0]):
            for k in (0.02, 0.05, 0.1, 0.2, 0.3):
                F.append(L), K.append(-k), A.append(al)
    F, K, A = map(np.array, (F, K, A))
    r = mf.evaluate(F, K, A)
    return MFData.from_arrays(F, K, A, r.fx_N, r.fy_N, r.mz_Nm)


def test_fit_recovers_curves_of_a_known_tir(pub):
    known = MagicFormula(_known(pub))
    loads = [2000.0, 4000.0, 6000.0, 8000.0]
    data = _grid(known, loads)
    fit = fit_mf61(data, pub["FNOMIN"], pub["UNLOADED_RADIUS"])
    assert fit.success
    for e in residuals_by_load(fit.model(), data):
        assert e["Fx_max_per_FN"] < 0.005 and e["Fy_max_per_FN"] < 0.005
        assert e["Mz_max_Nm"] < 0.005 * e["load_N"] * pub["UNLOADED_RADIUS"]
    # held-out points (between the fitted ones) agree as well
    F, K, A = 5000.0, -np.linspace(-0.18, 0.28, 9), np.radians(5.0)
    a, b = fit.model().evaluate(F, K, A), known.evaluate(F, K, A)
    assert np.max(np.abs(a.fx_N - b.fx_N)) / F < 0.005 and np.max(np.abs(a.fy_N - b.fy_N)) / F < 0.005


def test_fit_with_free_shifts_recovers_the_published_tir(pub):
    """Both signs of each slip: the shifts and asymmetry terms are fitted too."""
    known = MagicFormula({k: (0.0 if k.startswith("PP") else v) for k, v in pub.items()})
    loads = [3000.0, 6000.0, 9000.0]
    s = np.array([-0.3, -0.15, -0.08, -0.04, -0.02, -0.01, 0.0, 0.01, 0.02, 0.04, 0.08, 0.15, 0.3])
    a = np.radians([-12, -8, -5, -3, -2, -1, -0.5, 0.5, 1, 2, 3, 5, 8, 12])
    F, K, A = [], [], []
    for L in loads:
        F += [L] * (len(s) + len(a))
        K += list(s) + [0.0] * len(a)
        A += [0.0] * len(s) + list(a)
    F, K, A = map(np.array, (F, K, A))
    r = known.evaluate(F, K, A, combined=False)
    data = MFData.from_arrays(F, K, A, r.fx_N, r.fy_N, r.mz_Nm)
    fit = fit_mf61(data, pub["FNOMIN"], pub["UNLOADED_RADIUS"], free_shifts=True)
    m = fit.model().evaluate(F, K, A, combined=False)
    assert np.max(np.abs(m.fx_N - r.fx_N) / F) < 0.005
    assert np.max(np.abs(m.fy_N - r.fy_N) / F) < 0.005
