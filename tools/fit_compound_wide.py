"""How the spectrum of compound "passenger_wide" (scenarios/theory_passenger_wide.toml) was found.

The shift is fixed first: WLF with the universal constants (C1 = 17.44,
C2 = 51.6 K) about T_g = -45 C.  The six numbers of the relaxation spectrum
(`mjtire.theory.modulus.prony_from_spectrum`: log10 E_rubbery, log10 E_knee,
log10 tau_knee at T_g, alpha_glass, alpha_tail, the tail's length in decades,
and log10 E_glassy within 1-3.2 GPa) are then fitted by Nelder-Mead to the
default compound's 80 C branches (scenarios/theory_passenger.toml) at
1e-4..30 m/s (hot branch weighted twice, speeds above 1.5 m/s 0.3 times),
with a penalty that keeps the 10 Hz tan delta peak within -40..-20 C (a
passenger tread's glass transition).  The fit uses a coarse quadrature
(n_q 60, n_phi 8) and the default's D; the shipped table is computed with
the spec's own numerics.

    PYTHONPATH=. python tools/fit_compound_wide.py      # about a minute on one core

It prints the fitted numbers (rounded into the spec by hand) and the 80 C
branches of both compounds.  No compound of this family reproduces the
default's 80 C cold hump (1.89 at 0.8 m/s) with a T_g in that range: that
hump needs the glass transition inside the sliding frequencies at 80 C, a
10 Hz T_g near +43 C (the default's).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from mjtire.theory.friction import FrictionTheory
from mjtire.theory.modulus import WLFShift, prony_from_spectrum
from mjtire.theory.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent
T_G_C = -45.0


def build(x):
    lEr, lEk, ltk, ag, at, tail, lEg = x
    return prony_from_spectrum(10 ** lEr, 10 ** lEg, 10 ** lEk, ltk, ag, at, ltk + tail,
                               WLFShift(T_ref_C=T_G_C, C1=17.44, C2_K=51.6))


def tan_delta_peak_10Hz_C(m) -> float:
    T = np.arange(-70.0, 40.0, 0.5)
    E = np.array([complex(np.ravel(m.E(2 * np.pi * 10.0, t))[0]) for t in T])
    return float(T[np.argmax(E.imag / E.real)])


def main() -> None:
    spec = load_spec(str(ROOT / "scenarios/theory_passenger.toml"))
    old = spec.theory()
    D = old.D_m
    v = np.logspace(-4, 1.5, 17)
    wt = np.where(v <= 1.5, 1.0, 0.3)
    ref = old.branches(v, 80.0)

    def cost(x):
        lEr, lEk, ltk, ag, at, tail, lEg = x
        if not (5.5 < lEr < lEk < 8.8 and 0.1 < ag < 1.0 and 0.05 < at < 0.6 and 2 < tail < 25 and 9.0 <= lEg <= 9.5):
            return 1e3
        m = build(x)
        th = FrictionTheory(spec.roughness, m, spec.pressure_Pa, spec.nu, spec.thermal, n_q=60, n_phi=8, D_m=D)
        b = th.branches(v, 80.0, tol_K=0.05)
        c = np.sum(wt * (b.mu_cold - ref.mu_cold) ** 2) + 2 * np.sum(wt * (b.mu_hot - ref.mu_hot) ** 2)
        t = tan_delta_peak_10Hz_C(m)
        return c + 0.05 * (max(0.0, t + 20.0) ** 2 + max(0.0, -40.0 - t) ** 2)

    starts = [np.array([6.5, 7.8, ltk, ag, 0.3, 12.0, 9.0]) for ltk in (3.0, 5.0, 7.0, 9.0) for ag in (0.3, 0.6)]
    best = min((minimize(cost, x0, method="Nelder-Mead", options=dict(maxfev=600, xatol=1e-3, fatol=1e-5))
                for x0 in starts), key=lambda r: r.fun)
    r = minimize(cost, best.x, method="Nelder-Mead", options=dict(maxfev=1500, xatol=1e-4, fatol=1e-6))
    lEr, lEk, ltk, ag, at, tail, lEg = r.x
    m = build(r.x)
    print(f"E_rubbery_Pa = {10 ** lEr:.3g}\nE_glassy_Pa = {10 ** lEg:.3g}\nE_knee_Pa = {10 ** lEk:.3g}\n"
          f"log10_tau_knee = {ltk:.3f}\nalpha_glass = {ag:.3f}\nalpha_tail = {at:.3f}\n"
          f"log10_tau_max = {ltk + tail:.3f}\n10 Hz tan delta peak at {tan_delta_peak_10Hz_C(m):g} C; cost {r.fun:.3f}")
    b = FrictionTheory(spec.roughness, m, spec.pressure_Pa, spec.nu, spec.thermal, n_q=120, n_phi=16).branches(v, 80.0)
    print("v (m/s)   cold default/wide   hot default/wide")
    for vi, c0, c1, h0, h1 in zip(v, ref.mu_cold, b.mu_cold, ref.mu_hot, b.mu_hot):
        print(f"{vi:9.2e}   {c0:.3f} {c1:.3f}   {h0:.3f} {h1:.3f}")


if __name__ == "__main__":
    main()
