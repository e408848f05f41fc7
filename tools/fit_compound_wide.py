"""How the spectrum and T_g of compound "passenger_wide" (scenarios/theory_passenger_wide.toml) were found.

The shift's form is fixed: WLF with the universal constants (C1 = 17.44,
C2 = 51.6 K) about T_g up to T_g + 100 K, Arrhenius above with the value and
slope continuous (`mjtire.theory.modulus.WLFArrheniusShift`).  Eight numbers
are fitted by Nelder-Mead to the default compound's 80 C branches
(scenarios/theory_passenger.toml) at 1e-4..30 m/s: the relaxation spectrum's
seven (`mjtire.theory.modulus.prony_from_spectrum`: log10 E_rubbery, log10
E_knee, log10 tau_knee at T_g, alpha_glass, alpha_tail, the tail's length in
decades, log10 E_glassy within 1-3 GPa) and T_g within -55..-15 C.  The hot
branch weighs three times above 0.03 m/s (it sets the tire's mu-slip curve
past its peak), the cold branch 0.3 times above 1.5 m/s; a penalty keeps the
10 Hz tan delta peak within -40..-10 C and 5..30 K above T_g (a passenger
tread's).  The fit uses a coarse quadrature (n_q 60, n_phi 8) and the
default's D; the shipped table is computed with the spec's own numerics.

    PYTHONPATH=. python tools/fit_compound_wide.py      # about a minute and a half on one core

It prints the fitted numbers (rounded into the spec by hand) and the 80 C
branches of both compounds.  No compound of this family reproduces the
default's 80 C cold hump (1.89 at 0.8 m/s) with a T_g in that range: that
hump needs the glass transition inside the sliding frequencies at 80 C, a
10 Hz T_g near +43 C (the default's).  The fit's T_g is pressed against the
tan delta bound (-10 C): a steeper shift at 80 C (closer to T_g) is what
makes the hot branch fall with speed as the default's does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from mjtire.theory.friction import FrictionTheory
from mjtire.theory.modulus import WLFArrheniusShift, prony_from_spectrum
from mjtire.theory.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent
WLF_SPAN_K = 100.0  # WLF's classic range above T_g (Ferry, ch. 11)


def build(x):
    lEr, lEk, ltk, ag, at, tail, lEg, Tg = x
    return prony_from_spectrum(10 ** lEr, 10 ** lEg, 10 ** lEk, ltk, ag, at, ltk + tail,
                               WLFArrheniusShift(T_ref_C=Tg, T_cross_C=Tg + WLF_SPAN_K))


def tan_delta_peak_10Hz_C(m) -> float:
    T = np.arange(-70.0, 40.0, 0.5)
    E = np.array([complex(np.ravel(m.E(2 * np.pi * 10.0, t))[0]) for t in T])
    return float(T[np.argmax(E.imag / E.real)])


def main() -> None:
    spec = load_spec(str(ROOT / "scenarios/theory_passenger.toml"))
    old = spec.theory()
    D = old.D_m
    v = np.logspace(-4, 1.5, 17)
    w_cold = np.where(v <= 1.5, 1.0, 0.3)
    w_hot = np.where(v >= 0.03, 3.0, 1.0)
    ref = old.branches(v, 80.0)

    def cost(x):
        lEr, lEk, ltk, ag, at, tail, lEg, Tg = x
        if not (5.5 < lEr < lEk < 8.8 and 0.1 < ag < 1.0 and 0.05 < at < 0.6 and 2 < tail < 25
                and 9.0 <= lEg <= 9.477 and -55.0 <= Tg <= -15.0):  # E_glassy <= 3 GPa
            return 1e3
        m = build(x)
        th = FrictionTheory(spec.roughness, m, spec.pressure_Pa, spec.nu, spec.thermal, n_q=60, n_phi=8, D_m=D)
        b = th.branches(v, 80.0, tol_K=0.05)
        c = np.sum(w_cold * (b.mu_cold - ref.mu_cold) ** 2) + np.sum(w_hot * (b.mu_hot - ref.mu_hot) ** 2)
        t = tan_delta_peak_10Hz_C(m)
        return c + 0.05 * (max(0.0, t + 10.0) ** 2 + max(0.0, -40.0 - t) ** 2
                           + max(0.0, t - Tg - 30.0) ** 2 + max(0.0, Tg + 5.0 - t) ** 2)

    starts = [np.array([6.74, 8.79, 4.29, 0.68, 0.345, 13.08, 9.47, -35.0])] + [
        np.array([6.5, 7.8, ltk, 0.5, 0.3, 12.0, 9.2, Tg]) for ltk in (3.0, 6.0) for Tg in (-35.0, -20.0)]
    best = min((minimize(cost, x0, method="Nelder-Mead", options=dict(maxfev=800, xatol=1e-3, fatol=1e-5))
                for x0 in starts), key=lambda r: r.fun)
    r = minimize(cost, best.x, method="Nelder-Mead", options=dict(maxfev=2000, xatol=1e-4, fatol=1e-6))
    lEr, lEk, ltk, ag, at, tail, lEg, Tg = r.x
    m = build(r.x)
    print(f"E_rubbery_Pa = {10 ** lEr:.3g}\nE_glassy_Pa = {10 ** lEg:.3g}\nE_knee_Pa = {10 ** lEk:.3g}\n"
          f"log10_tau_knee = {ltk:.3f}\nalpha_glass = {ag:.3f}\nalpha_tail = {at:.3f}\n"
          f"log10_tau_max = {ltk + tail:.3f}\nT_ref_C = {Tg:.2f}\nT_cross_C = {Tg + WLF_SPAN_K:.2f}\n"
          f"10 Hz tan delta peak at {tan_delta_peak_10Hz_C(m):g} C; cost {r.fun:.3f}")
    b = FrictionTheory(spec.roughness, m, spec.pressure_Pa, spec.nu, spec.thermal, n_q=120, n_phi=16).branches(v, 80.0)
    print("v (m/s)   cold default/wide   hot default/wide")
    for vi, c0, c1, h0, h1 in zip(v, ref.mu_cold, b.mu_cold, ref.mu_hot, b.mu_hot):
        print(f"{vi:9.2e}   {c0:.3f} {c1:.3f}   {h0:.3f} {h1:.3f}")


if __name__ == "__main__":
    main()
