"""Camber in the Magic Formula fit and in `mjtire tir`: the MF 6.1 camber terms of F_y and M_z.

The reference is the published MF 6.1 file (tests/data/published_mf61.tir), whose camber terms
are all non-zero.  Sign: MF's gamma > 0 tilts the top of the wheel to the right seen from
behind (ISO / TYDEX W, y left); mjtire's camber > 0 leans left; gamma = -camber.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from mjtire.fit_mf import MFData, fit_mf61, residuals_by_camber
from mjtire.magic_formula import MagicFormula, from_mjtire_camber
from mjtire.tir import read_tir
from mjtire.tir_export import build_tir, sweep_data

PUBLISHED = Path(__file__).parent / "data" / "published_mf61.tir"
CAMBER_TERMS = ("PKY3", "PKY5", "PKY6", "PKY7", "PVY3", "PVY4", "PEY4", "PEY5", "PDY3", "QHZ3", "QHZ4", "QBZ4",
                "QBZ5", "QDZ3", "QDZ4", "QEZ5", "QDZ8", "QDZ9", "QDZ10", "QDZ11")


@pytest.fixture(scope="module")
def pub():
    return read_tir(PUBLISHED).coefficients()


def _lateral(mf, loads, alphas_deg, gammas, kappas=()):
    """Pure slip points of `mf` (kappa = 0 over alpha x gamma, and alpha = gamma = 0 over kappas)."""
    F, A, G = (v.ravel() for v in np.meshgrid(loads, np.radians(alphas_deg), gammas, indexing="ij"))
    K = np.zeros_like(F)
    if len(kappas):
        Fk, Kk = (v.ravel() for v in np.meshgrid(loads, kappas, indexing="ij"))
        F, K, A, G = np.r_[F, Fk], np.r_[K, Kk], np.r_[A, 0 * Fk], np.r_[G, 0 * Fk]
    r = mf.evaluate(F, K, A, G, combined=False)
    return MFData.from_arrays(F, K, A, r.fx_N, r.fy_N, r.mz_Nm, G)


ALPHAS = [-12, -8, -5, -3, -2, -1, -0.5, 0, 0.5, 1, 2, 3, 5, 8, 12]


def test_published_tir_camber_sign_is_iso():
    """gamma > 0 (top to the right): camber thrust to the right, F_y < 0, as PKY6 < 0 says."""
    mf = MagicFormula.from_tir(PUBLISHED)
    kg, mg = mf.camber_stiffness(np.array([3000.0, 6000.0]))
    assert np.all(kg < 0) and mf.c["PKY6"] < 0
    assert float(mf.evaluate(6000.0, 0.0, 0.0, 0.05).fy_N) < float(mf.evaluate(6000.0, 0.0, 0.0, 0.0).fy_N)
    assert float(from_mjtire_camber(math.radians(4.0))) == pytest.approx(-math.radians(4.0))


def test_fit_recovers_the_published_camber_terms(pub):
    """Curves of the published file (shifts and camber terms, pressure terms 0) at five cambers
    and both signs of alpha fit back within 0.5 % of F_N, and so do held-out cambers."""
    known = MagicFormula({k: (0.0 if k.startswith("PP") else v) for k, v in pub.items()})
    loads = [3000.0, 6000.0, 9000.0]
    gammas = np.array([-0.06, -0.03, 0.0, 0.03, 0.06])
    kappas = np.array([-0.3, -0.15, -0.08, -0.04, -0.02, -0.01, 0.0, 0.01, 0.02, 0.04, 0.08, 0.15, 0.3])
    data = _lateral(known, loads, ALPHAS, gammas, kappas)
    fit = fit_mf61(data, pub["FNOMIN"], pub["UNLOADED_RADIUS"], free_shifts=True)
    assert fit.success and [s.name for s in fit.stages][-2:] == ["Fy camber", "Mz camber"]
    assert set(CAMBER_TERMS) <= {n for s in fit.stages for n in s.names}
    R0 = pub["UNLOADED_RADIUS"]
    for e in residuals_by_camber(fit.model(), data):
        assert e["Fy_max_per_FN"] < 0.005
        assert e["Mz_max_Nm"] < 0.005 * e["load_N"] * R0
    assert {round(e["gamma_rad"], 9) for e in residuals_by_camber(fit.model(), data)} == set(gammas.round(9))
    held = _lateral(known, [4500.0, 7500.0], [-7, -2.5, 1.5, 6, 10], [-0.045, -0.015, 0.015, 0.045])
    m = fit.model().evaluate(held.Fz, held.kappa, held.alpha, held.gamma, combined=False)
    assert np.max(np.abs(m.fy_N - held.fy) / held.Fz) < 0.005
    assert np.max(np.abs(m.mz_Nm - held.mz) / (held.Fz * R0)) < 0.005
    kg_fit, _ = fit.model().camber_stiffness(np.array(loads))
    kg_pub, _ = known.camber_stiffness(np.array(loads))
    assert kg_fit == pytest.approx(kg_pub, rel=1e-3)


def test_one_camber_magnitude_fits_the_terms_it_can_tell_apart(pub):
    """With one |gamma| the terms in gamma^2 beside |gamma| (PKY5, PEY5, QDZ4) and gamma |gamma|
    (QDZ10-11) are not fitted; the M_z ones are the same columns as QDZ3 and QDZ8-9 then, which take
    them up: a tire without PKY5 and PEY5 is met within 0.5 % of F_N."""
    known = MagicFormula({k: (0.0 if k.startswith("PP") or k in ("PKY5", "PEY5") else v) for k, v in pub.items()})
    data = _lateral(known, [3000.0, 6000.0, 9000.0], ALPHAS, np.array([-0.05, 0.0, 0.05]))
    fit = fit_mf61(data, pub["FNOMIN"], pub["UNLOADED_RADIUS"], free_shifts=True)
    fitted = {n for s in fit.stages for n in s.names}
    assert not fitted & {"PKY5", "PEY5", "QDZ4", "QDZ10", "QDZ11"}
    assert {"PKY6", "PKY7", "PVY3", "PVY4", "PKY3", "PDY3", "PEY4", "QDZ3", "QDZ8", "QHZ3", "QBZ4"} <= fitted
    for e in residuals_by_camber(fit.model(), data):
        assert e["Fy_max_per_FN"] < 0.005 and e["Mz_max_Nm"] < 0.005 * e["load_N"] * pub["UNLOADED_RADIUS"]


def test_mirrored_camber_data_gives_the_mirrored_fit(pub):
    """Data at gamma > 0 only, and the same data mirrored (alpha, gamma, F_y, M_z negated; as
    mjtire's tire mirrors, tests/test_camber_spin.py): the two fits mirror each other, at the
    data and beyond it (the other sign of gamma), and their camber thrust has the same sign."""
    c = {k: (0.0 if k.startswith("PP") else v) for k, v in pub.items()}
    for k in ("PHY1", "PHY2", "PVY1", "PVY2", "PEY3", "QHZ1", "QHZ2", "QDZ6", "QDZ7", "QBZ9", "QBZ10", "QEZ4"):
        c[k] = 0.0  # a tire symmetric at zero camber, as mjtire's
    known = MagicFormula(c)
    data = _lateral(known, [3000.0, 6000.0, 9000.0], ALPHAS, np.array([0.0, 0.03, 0.06]))
    mirror = MFData.from_arrays(data.Fz, data.kappa, -data.alpha, data.fx, -data.fy, -data.mz, -data.gamma)
    a = fit_mf61(data, pub["FNOMIN"], pub["UNLOADED_RADIUS"]).model()
    b = fit_mf61(mirror, pub["FNOMIN"], pub["UNLOADED_RADIUS"]).model()
    F, A, G = (v.ravel() for v in np.meshgrid([4000.0, 8000.0], np.radians([-9, -3, 0, 2, 6]), [-0.05, 0.02, 0.05],
                                              indexing="ij"))
    ra, rb = a.evaluate(F, 0.0, A, G, combined=False), b.evaluate(F, 0.0, -A, -G, combined=False)
    assert np.max(np.abs(ra.fy_N + rb.fy_N) / F) < 0.005
    assert np.max(np.abs(ra.mz_Nm + rb.mz_Nm) / (F * pub["UNLOADED_RADIUS"])) < 0.005
    ka, kb = a.camber_stiffness(6000.0)[0], b.camber_stiffness(6000.0)[0]
    assert ka < 0 and kb == pytest.approx(ka, rel=1e-3)


def test_sweep_rows_map_mjtire_camber_to_mf_gamma_and_the_tir_range():
    rows = {"pure_y": [dict(load_N=4000.0, slip=0.0, slip_angle_deg=1.0, Fx_N=0.0, Fy_N=-900.0, Mz_Nm=20.0)],
            "camber": [dict(load_N=4000.0, slip=0.0, slip_angle_deg=0.0, Fx_N=-1.0, Fy_N=200.0, Mz_Nm=40.0,
                            camber_deg=4.0)]}
    d = sweep_data(rows)
    assert d.gamma.tolist() == [0.0, -math.radians(4.0)]
    assert d.pure_y.tolist() == [True, False] and d.cambered_y.tolist() == [False, True]
    from mjtire.params import TireParams

    t = build_tir({"FNOMIN": 4000.0, "UNLOADED_RADIUS": 0.3}, TireParams(), speed_mps=20.0, inflation_Pa=2.2e5,
                  loads_N=(4000.0,), slips=[0.1], angles_deg=[8.0], gammas_rad=[-0.07, 0.05])
    assert t.get("CAMMIN") == -0.07 and t.get("CAMMAX") == 0.05
