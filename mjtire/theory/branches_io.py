"""The branches CSV (the contract with the tire team).

``#`` comment lines, metadata as ``# key = value`` (``D_m``, ``T_ref_C``, ``wlf_C1``,
``wlf_C2``, ``source``), then the header ``T_C,v_mps,mu_cold,mu_hot`` and one block
of rows per background temperature, v increasing and log-spaced.
"""
from __future__ import annotations

import os
import tempfile

import numpy as np

__all__ = ["write_branches_csv", "read_branches_csv"]


def write_branches_csv(path: str, branches: list, D_m: float, meta: dict | None = None) -> None:
    """Write ``branches`` (list of :class:`mjtire.theory.friction.Branches`) atomically
    (temporary file in the same folder, then ``os.replace``)."""
    lines = ["# mjtire friction branches (Persson theory, mjtire.theory)", f"# D_m = {D_m:.6g}"]
    for k, v in (meta or {}).items():
        lines.append(f"# {k} = {v}")
    lines.append("T_C,v_mps,mu_cold,mu_hot")
    for b in branches:
        for v, c, h in zip(b.v_mps, b.mu_cold, b.mu_hot):
            lines.append(f"{b.T0_C:g},{v:.6e},{c:.6f},{h:.6f}")
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".branches-", suffix=".csv", dir=folder)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write("\n".join(lines) + "\n")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_branches_csv(path: str):
    """Return (meta dict of str, array with columns T_C, v_mps, mu_cold, mu_hot)."""
    meta = {}
    rows = []
    with open(path) as fh:
        for line in fh:
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                if "=" in s:
                    k, _, v = s[1:].partition("=")
                    meta[k.strip()] = v.strip()
                continue
            if s.startswith("T_C"):
                continue
            rows.append([float(x) for x in s.split(",")])
    return meta, np.asarray(rows, float)
