"""Command-line entry for the branches: ``mjtire branches SPEC.toml --out FILE.csv``."""
from __future__ import annotations

import sys

from .branches_io import write_branches_csv, write_pressure_branches_csv
from .modulus import WLFShift
from .spec import SpecError, load_spec

__all__ = ["branches_main", "compute_branches", "compute_pressure_branches"]


def compute_branches(spec):
    """(theory, list of Branches) for a :class:`mjtire.theory.spec.BranchSpec`."""
    th = spec.theory()
    return th, [th.branches(spec.v_mps, T) for T in spec.temperatures_C]


def compute_pressure_branches(spec, jobs: int = 1):
    """({pressure: [Branches per temperature]}, {pressure: D_m}) over
    `spec.pressures_Pa`, the pressures on `jobs` processes."""
    ps = list(spec.pressures_Pa)
    if jobs > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(jobs) as pool:
            results = list(pool.map(_one_pressure, [spec] * len(ps), ps))
    else:
        results = [_one_pressure(spec, p) for p in ps]
    return {p: r[0] for p, r in zip(ps, results)}, {p: r[1] for p, r in zip(ps, results)}


def _one_pressure(spec, p):
    th = spec.theory(p)
    return [th.branches(spec.v_mps, T) for T in spec.temperatures_C], th.D_m


def branches_main(spec_path: str, out_path: str) -> int:
    """Compute cold/hot branches from a TOML spec and write the branches CSV.

    Returns 0 on success; on a bad spec prints one line ``error: <field>: <problem>``
    to stderr and returns 2.
    """
    from ..io import check_output_file
    from ..params import ParameterError

    try:
        spec = load_spec(spec_path)
        th = spec.theory()
        D = th.D_m
        check_output_file(out_path, "--out")  # before the (slow) theory runs
    except (SpecError, ParameterError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    shift = spec.modulus.shift
    meta = {"T_ref_C": f"{shift.T_ref_C:g}", "source": f"mjtire.theory from {spec_path}"}
    if isinstance(shift, WLFShift):
        meta.update({"wlf_C1": f"{shift.C1:g}", "wlf_C2": f"{shift.C2_K:g}"})
    try:
        if spec.pressures_Pa is None:
            brs = [th.branches(spec.v_mps, T) for T in spec.temperatures_C]
            write_branches_csv(out_path, brs, D, meta)
        else:
            # One theory per nominal pressure: P(q), hence D, and the heat follow it.
            by_p, D_by_p = compute_pressure_branches(spec)
            write_pressure_branches_csv(out_path, by_p, D_by_p, meta)
    except OSError as e:
        print(f"error: out: {e.strerror or e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # python -m mjtire.theory.cli SPEC OUT
    sys.exit(branches_main(sys.argv[1], sys.argv[2]))
