"""The branches CSV (the contract with the tire, `mjtire.friction.load_branches`).

The theory's branches are written through `mjtire.friction.Branches`, the
type the tire reads, so that the two sides share one format and one writer.
"""

from __future__ import annotations

import numpy as np

from ..friction import Branches

__all__ = ["write_branches_csv", "write_pressure_branches_csv"]


def write_branches_csv(path: str, branches: list, D_m: float, meta: dict | None = None) -> None:
    """Write `branches` (list of `mjtire.theory.friction.Branches`, one per
    temperature, on one speed grid) atomically; `meta` may give T_ref_C,
    wlf_C1, wlf_C2 and source."""
    meta = dict(meta or {})
    v = np.asarray(branches[0].v_mps, float)
    for b in branches[1:]:
        if not np.array_equal(np.asarray(b.v_mps, float), v):
            raise ValueError("all temperatures must share one speed grid")
    num = lambda k: float(meta[k]) if k in meta else None  # noqa: E731
    Branches(np.array([float(b.T0_C) for b in branches]), np.log10(v),
             np.array([b.mu_cold for b in branches], float), np.array([b.mu_hot for b in branches], float),
             D_m=float(D_m), T_ref_C=num("T_ref_C"), wlf_C1=num("wlf_C1"), wlf_C2=num("wlf_C2"),
             source=str(meta.get("source", "mjtire.theory"))).to_csv(path)


def write_pressure_branches_csv(path: str, by_pressure: dict, D_by_pressure: dict, meta: dict | None = None) -> None:
    """Write branches over pressure atomically: `by_pressure` maps each nominal
    pressure (Pa) to its list of `mjtire.theory.friction.Branches` (one per
    temperature, the same temperatures and speeds at every pressure), and
    `D_by_pressure` the macroasperity diameter there (m).  The file has the
    p_Pa column and a ``# D_m_at_p_Pa`` line; ``# D_m`` is D at the middle
    pressure (for readers that take one D)."""
    meta = dict(meta or {})
    ps = sorted(by_pressure)
    first = by_pressure[ps[0]]
    v = np.asarray(first[0].v_mps, float)
    temps = [float(b.T0_C) for b in first]
    for p in ps:
        if [float(b.T0_C) for b in by_pressure[p]] != temps:
            raise ValueError("every pressure must have the same temperatures")
        for b in by_pressure[p]:
            if not np.array_equal(np.asarray(b.v_mps, float), v):
                raise ValueError("all temperatures and pressures must share one speed grid")
    cold = np.array([[by_pressure[p][i].mu_cold for p in ps] for i in range(len(temps))], float)
    hot = np.array([[by_pressure[p][i].mu_hot for p in ps] for i in range(len(temps))], float)
    num = lambda k: float(meta[k]) if k in meta else None  # noqa: E731
    Branches(np.array(temps), np.log10(v), cold, hot, D_m=float(D_by_pressure[ps[len(ps) // 2]]),
             T_ref_C=num("T_ref_C"), wlf_C1=num("wlf_C1"), wlf_C2=num("wlf_C2"),
             source=str(meta.get("source", "mjtire.theory")), pressures_Pa=np.array(ps, float),
             D_at_p_m=np.array([float(D_by_pressure[p]) for p in ps])).to_csv(path)
