"""The branches CSV (the contract with the tire, `mjtire.friction.load_branches`).

The theory's branches are written through `mjtire.friction.Branches`, the
type the tire reads, so that the two sides share one format and one writer.
"""

from __future__ import annotations

import numpy as np

from ..friction import Branches

__all__ = ["write_branches_csv"]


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
