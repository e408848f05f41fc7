"""The `mjtire` command: thin subcommands over the library.

    mjtire sweep SCENARIO.toml --out DIR [--set k=v ...] [--rrd FILE] [--jobs N]
    mjtire run SCENARIO.toml --out DIR [--set k=v ...] [--rrd FILE]
    mjtire plot DIR [DIR ...] [--out DIR]
    mjtire branches SPEC.toml --out FILE.csv
    mjtire tir SCENARIO.toml --out FILE.tir [--set k=v ...] [--jobs N] [--dask ADDRESS] [--restart]
    mjtire fit-body TARGETS.toml --out PARAMS.toml [--restart]

A user mistake (bad key, value, path or model) prints one line
`error: <field>: <problem>` and exits with status 2, without a traceback.
A simulation that goes non-finite exits with status 3 and says where and when.
SIGINT (130) and SIGTERM (143) stop the whole command promptly: a sweep's
workers stop with it and its journal keeps the finished points; a run keeps
its timeseries up to the last checkpoint and closes its recording.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from .params import ParameterError


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="mjtire", description="Persson lattice tire for MuJoCo: studies, ABS runs, figures.")
    sub = ap.add_subparsers(dest="verb", required=True)

    sw = sub.add_parser("sweep", help="steady mu-slip / mu-theta curves of a kind = 'sweep' scenario")
    sw.add_argument("scenario")
    sw.add_argument("--out", required=True, help="output directory (curve.csv, summary.json)")
    sw.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    sw.add_argument("--rrd", default=None, help="also write a Rerun recording")
    sw.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores, at most 2)")
    sw.add_argument("--dask", default=None, metavar="ADDRESS",
                    help="run the points on a Dask scheduler (pip install 'mjtire[dask]')")
    sw.add_argument("--restart", action="store_true", help="ignore the points already done in DIR")

    rn = sub.add_parser("run", help="a kind = 'vehicle' scenario in MuJoCo (e.g. ABS braking)")
    rn.add_argument("scenario")
    rn.add_argument("--out", required=True, help="output directory (timeseries.csv, summary.json)")
    rn.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    rn.add_argument("--rrd", default=None, help="also write a Rerun recording")

    pl = sub.add_parser("plot", help="PNG figures from result directories (needs matplotlib)")
    pl.add_argument("dirs", nargs="+")
    pl.add_argument("--out", default=None, help="where to write the PNGs (default: the first DIR)")
    pl.add_argument("--tir", default=None, metavar="FILE.tir", help="also draw this Magic Formula file over the curves")

    br = sub.add_parser("branches", help="friction branches from the full theory, as a CSV the tire reads")
    br.add_argument("spec")
    br.add_argument("--out", required=True)

    tr = sub.add_parser("tir", help="fit a Magic Formula 6.1 .tir file to the tire's sweeps")
    tr.add_argument("scenario")
    tr.add_argument("--out", required=True, help="the .tir to write (beside it: _fit.json, _fit.png, _sweeps/)")
    tr.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    tr.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores, at most 2)")
    tr.add_argument("--dask", default=None, metavar="ADDRESS", help="run the sweeps' points on a Dask scheduler")
    tr.add_argument("--restart", action="store_true", help="ignore the sweep points already done")

    fb = sub.add_parser("fit-body", help="fit the eight body springs and dampers to stiffness and mode targets")
    fb.add_argument("targets")
    fb.add_argument("--out", required=True, help="the fitted [tire] table as TOML (beside it: _fit.json, _journal.jsonl)")
    fb.add_argument("--restart", action="store_true", help="ignore the evaluations already journaled")
    return ap


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like SIGINT's KeyboardInterrupt, so that the same
    cleanup runs (workers stopped, journal and checkpoints kept, recording closed)."""


def _on_sigterm(signum, frame):
    raise Terminated()


_INTERRUPTED = {
    "sweep": "completed points are kept in {out}/points.jsonl and a rerun resumes",
    "run": "the timeseries up to the last checkpoint is in {out}/timeseries.csv",
}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    old_term = signal.signal(signal.SIGTERM, _on_sigterm) if in_main_thread else None
    try:
        return _dispatch(args)
    except Terminated:
        print(_interrupted_line(args, "SIGTERM"), file=sys.stderr)
        return 128 + signal.SIGTERM
    except KeyboardInterrupt:
        print(_interrupted_line(args, "SIGINT"), file=sys.stderr)
        return 130
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, old_term)


def _interrupted_line(args, what: str) -> str:
    tail = _INTERRUPTED.get(args.verb)
    return f"interrupted ({what})" + (f"; {tail.format(out=args.out)}" if tail else "")


def _dispatch(args) -> int:
    try:
        if args.verb == "sweep":
            from .sweep import sweep_main

            return sweep_main(args)
        if args.verb == "run":
            from .vehicle import run_main

            return run_main(args)
        if args.verb == "plot":
            from .plot import plot_main

            return plot_main(args)
        if args.verb == "branches":
            from .theory.cli import branches_main

            return branches_main(args.spec, args.out)
        if args.verb == "tir":
            from .tir_export import tir_main

            return tir_main(args)
        if args.verb == "fit-body":
            from .fit_body import fit_body_main

            return fit_body_main(args)
    except ParameterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except _simulation_errors() as exc:
        print(f"simulation failed: {exc}", file=sys.stderr)
        return 3
    return 0


def _simulation_errors():
    from .mj_warnings import MujocoWarning
    from .tire import TireError

    return (TireError, MujocoWarning)


if __name__ == "__main__":
    sys.exit(main())
