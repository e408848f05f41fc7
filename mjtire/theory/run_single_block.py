"""Run the single-block check from a TOML scenario.

``python -m mjtire.theory.run_single_block scenarios/single_block_check.toml [OUT_DIR]``
writes ``single_block.png`` and ``single_block.csv`` (slip, mu_full, mu_law).
The scenario has a ``[theory]`` key ``spec`` (a branches spec, for road, compound
and pressure) and a ``[block]`` section with the fields of
:class:`mjtire.theory.single_block.SingleBlockParams`.
"""
from __future__ import annotations

import os
import sys
import time
import tomllib

import numpy as np

from .single_block import SingleBlockParams, single_block_check
from .spec import load_spec


def run(path: str, out_dir: str = "."):
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    base = os.path.dirname(os.path.abspath(path))
    spec_path = data["theory"]["spec"]
    spec_path = spec_path if os.path.isabs(spec_path) else os.path.join(base, spec_path)
    spec = load_spec(spec_path)
    blk = dict(data.get("block", {}))
    if "slips" in blk:
        blk["slips"] = tuple(blk["slips"])
    params = SingleBlockParams(**blk)
    th = spec.theory()
    t0 = time.perf_counter()
    res = single_block_check(th, params)
    el = time.perf_counter() - t0
    os.makedirs(out_dir, exist_ok=True)
    from .figures import single_block_figure

    single_block_figure(res, os.path.join(out_dir, "single_block.png"))
    np.savetxt(os.path.join(out_dir, "single_block.csv"), np.column_stack([res.slips, res.mu_full, res.mu_law]),
               delimiter=",", header=f"D_m = {res.D_m:.6g}\nslip,mu_full,mu_cold_hot_law", fmt="%.6g")
    print(f"D = {res.D_m * 1e3:.3f} mm, r0 = {res.r0_m * 1e3:.3f} mm, {el:.1f} s")
    for s, a, b, dT in zip(res.slips, res.mu_full, res.mu_law, res.dT_full):
        print(f"s = {s:<7g} mu_full = {a:.4f}  mu_law = {b:.4f}  diff = {a - b:+.4f}  max dT = {dT.max():.1f} K")
    print(f"max |mu_full - mu_law| = {res.max_abs_difference:.4f}")
    return res


if __name__ == "__main__":
    run(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else ".")
