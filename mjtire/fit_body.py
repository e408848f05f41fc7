"""`mjtire fit-body TARGETS.toml --out PARAMS.toml`: the eight body springs fitted to tire data.

As in Persson's paper (MODEL.md section 4), the eight spring and damping
values of the lattice (tread area and sidewalls: k, gamma, k', gamma'; here
`LatticeParams`' membrane moduli and damping times) are fitted with the
Nelder-Mead method to measured data: the longitudinal slip stiffness C_x
and the cornering stiffness C_alpha at a few loads (`mjtire.rig`
`slip_stiffness` and `cornering_stiffness`, steady rig runs), and the
frequency and damping ratio of the lowest rotational (x) and lateral (y)
modes (`mjtire.lattice.modes.lowest_mode`).

Targets file:

    name = "..."                       # optional; cite the source in comments
    [tire]                             # optional: preset / size / inflation_Pa / fidelity / lattice ...
    [footprint]                        # optional, as in a scenario
    [friction]                         # optional
    [targets]
    speed_mps = 16.6                   # of the stiffness runs
    loads_N = [3000, 6000, 9000]
    slip_stiffness_N = [..]            # C_x per load, N per unit slip
    cornering_stiffness_N_per_rad = [..]
    rotational_mode_Hz = 70.0
    rotational_damping_ratio = 0.04
    lateral_mode_Hz = 40.0
    lateral_damping_ratio = 0.04
    [weights]                          # optional, same names, default 1
    [fit]
    max_evaluations = 400
    bounds_factor = 20.0               # each parameter within start / f .. start * f
    initial_step = 0.3                 # simplex edge in log(parameter)
    xatol = 1e-3                       # in log(parameter)
    fatol = 1e-10
    parameters = [...]                 # optional: fit only these of the eight (the others stay)

Any subset of the targets may be given (at least one); stiffness lists
must have one value per load.  The objective is the weighted sum of
squared relative errors.  The search runs in log(parameter) with bounds,
from the tire's own values (or `[fit] start`, a table of lattice fields).

Outputs: PARAMS.toml (a `[tire]` table with the fitted `[tire.lattice]`,
which a scenario's `[tire]` accepts), `<stem>_fit.json` (targets, model
values, relative errors, evaluations, convergence) and
`<stem>_journal.jsonl` (one line per evaluation, fsync'ed: the parameters
and the model's values; a rerun with the same tire, loads, speed, set of
targets, start and fitted parameters replays it, so an interrupted fit
resumes where it was; new target values or weights reuse the model values;
anything else starts afresh, and `--restart` forces that).  A fit that
stops at max_evaluations without converging still writes its best point,
says so, and exits 2.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .io import write_json_atomic, write_text_atomic
from .params import LatticeParams, TireParams
from .scenario import ScenarioError, check_keys, load_toml, number, number_list, tire_params

BODY_FIELDS = ("tread_elongation_N_per_m", "tread_elongation_damping_s", "tread_bending_N_per_m",
               "tread_bending_damping_s", "sidewall_elongation_N_per_m", "sidewall_elongation_damping_s",
               "sidewall_bending_N_per_m", "sidewall_bending_damping_s")
"""The eight body parameters (LatticeParams fields) that are fitted."""
MODE_TARGETS = ("rotational_mode_Hz", "rotational_damping_ratio", "lateral_mode_Hz", "lateral_damping_ratio")
LOAD_TARGETS = ("slip_stiffness_N", "cornering_stiffness_N_per_rad")
_TOP = {"name", "description", "tire", "footprint", "friction", "targets", "weights", "fit"}
_FIT = {"max_evaluations", "bounds_factor", "initial_step", "xatol", "fatol", "start", "parameters"}


@dataclass(frozen=True)
class BodyTargets:
    """Validated targets: per-load stiffnesses (N, N/rad) and mode figures (Hz, -); None where not given."""

    params: TireParams
    loads_N: tuple[float, ...] = ()
    speed_mps: float = 27.0
    values: dict = field(default_factory=dict)
    """name -> float (modes) or tuple per load (stiffnesses)."""
    weights: dict = field(default_factory=dict)
    max_evaluations: int = 400
    bounds_factor: float = 20.0
    initial_step: float = 0.3
    xatol: float = 1e-3
    fatol: float = 1e-10
    start: dict = field(default_factory=dict)
    tire_table: dict = field(default_factory=dict)
    name: str = ""
    parameters: tuple[str, ...] = BODY_FIELDS

    @property
    def key(self) -> str:
        """Hash of everything a model evaluation depends on (the journal's tag; not the target values)."""
        data = {"params": self.params.to_dict(), "loads": self.loads_N, "speed": self.speed_mps,
                "which": sorted(self.values), "parameters": self.parameters, "start": self.start}
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def targets_from_dict(data: dict, base_dir: Path) -> BodyTargets:
    if not isinstance(data, dict):
        raise ScenarioError("targets", "must be a table")
    for k in data:
        if k not in _TOP:
            raise ScenarioError(k, f"unknown key (known: {', '.join(sorted(_TOP))})")
    params = tire_params(data, base_dir)
    t = check_keys(data.get("targets"), set(MODE_TARGETS) | set(LOAD_TARGETS) | {"loads_N", "speed_mps"}, "targets")
    values: dict = {}
    for k in MODE_TARGETS:
        if k in t:
            hi = 1.0 if k.endswith("ratio") else 1e4
            values[k] = number(t[k], f"targets.{k}", 0.0, hi)
            if values[k] <= 0:
                raise ScenarioError(f"targets.{k}", f"must be > 0, got {t[k]!r}")
    loads: list[float] = []
    if any(k in t for k in LOAD_TARGETS):
        if "loads_N" not in t:
            raise ScenarioError("targets.loads_N", "is required with slip_stiffness_N or cornering_stiffness_N_per_rad")
        loads = number_list(t["loads_N"], "targets.loads_N", 1.0, 1e6)
        for k in LOAD_TARGETS:
            if k in t:
                v = number_list(t[k], f"targets.{k}", 1.0, 1e9)
                if len(v) != len(loads):
                    raise ScenarioError(f"targets.{k}", f"needs one value per load ({len(loads)}), got {len(v)}")
                values[k] = tuple(v)
    if not values:
        raise ScenarioError("targets", f"none given (known: {', '.join(MODE_TARGETS + LOAD_TARGETS)})")
    speed = number(t.get("speed_mps", 27.0), "targets.speed_mps", 0.5, 100.0)
    w = check_keys(data.get("weights"), set(MODE_TARGETS) | set(LOAD_TARGETS), "weights")
    weights = {k: number(w.get(k, 1.0), f"weights.{k}", 0.0) for k in values}
    f = check_keys(data.get("fit"), _FIT, "fit")
    nmax = f.get("max_evaluations", 400)
    if not isinstance(nmax, int) or isinstance(nmax, bool) or nmax < 1:
        raise ScenarioError("fit.max_evaluations", f"must be a positive integer, got {nmax!r}")
    start = check_keys(f.get("start"), set(BODY_FIELDS), "fit.start")
    for k, v in start.items():
        if number(v, f"fit.start.{k}") <= 0:
            raise ScenarioError(f"fit.start.{k}", f"must be > 0, got {v!r}")
    names = f.get("parameters", list(BODY_FIELDS))
    if not isinstance(names, list) or not names or any(n not in BODY_FIELDS for n in names) or len(set(names)) < len(names):
        raise ScenarioError("fit.parameters", f"must be a list of distinct names from {', '.join(BODY_FIELDS)}, "
                                              f"got {names!r}")
    return BodyTargets(params, tuple(loads), speed, values, weights, nmax,
                       number(f.get("bounds_factor", 20.0), "fit.bounds_factor", 1.0001),
                       number(f.get("initial_step", 0.3), "fit.initial_step", 1e-6, 5.0),
                       number(f.get("xatol", 1e-3), "fit.xatol", 1e-12), number(f.get("fatol", 1e-10), "fit.fatol", 0.0),
                       {k: float(v) for k, v in start.items()}, dict(data.get("tire") or {}), str(data.get("name", "")),
                       tuple(names))


def load_targets(path: str | Path) -> BodyTargets:
    path = Path(path)
    return targets_from_dict(load_toml(path), path.resolve().parent)


# -- the model side ---------------------------------------------------------------
def with_body(params: TireParams, body: dict[str, float]) -> TireParams:
    return params.replace(lattice=replace(params.lattice, **body))


def body_of(lattice: LatticeParams) -> dict[str, float]:
    return {k: float(getattr(lattice, k)) for k in BODY_FIELDS}


def model_values(params: TireParams, targets: BodyTargets) -> dict:
    """The model's value of every target `targets` names (stiffnesses only when asked: they take rig runs)."""
    from . import rig
    from .lattice.layout import body_layout
    from .lattice.modes import lowest_mode
    from .tire import Tire

    out: dict = {}
    if any(k in targets.values for k in MODE_TARGETS):
        body = body_layout(params.lattice)
        rot, lat = lowest_mode(body, 0), lowest_mode(body, 1)
        out.update(rotational_mode_Hz=rot.frequency_Hz, rotational_damping_ratio=rot.damping_ratio,
                   lateral_mode_Hz=lat.frequency_Hz, lateral_damping_ratio=lat.damping_ratio)
    if "slip_stiffness_N" in targets.values:
        tire = Tire(params)
        out["slip_stiffness_N"] = tuple(rig.slip_stiffness(tire, targets.speed_mps, L) for L in targets.loads_N)
    if "cornering_stiffness_N_per_rad" in targets.values:
        tire = Tire(params)
        out["cornering_stiffness_N_per_rad"] = tuple(rig.cornering_stiffness(tire, targets.speed_mps, L)
                                                     for L in targets.loads_N)
    return {k: v for k, v in out.items() if k in targets.values}


def relative_errors(model: dict, targets: BodyTargets) -> dict:
    out = {}
    for k, target in targets.values.items():
        if isinstance(target, tuple):
            out[k] = [float(m / t - 1.0) for m, t in zip(model[k], target)]
        else:
            out[k] = float(model[k] / target - 1.0)
    return out


def objective(errors: dict, targets: BodyTargets) -> float:
    return float(sum(targets.weights[k] * float(np.sum(np.square(e))) for k, e in errors.items()))


# -- the journal ------------------------------------------------------------------
class EvalJournal:
    """One JSON line per evaluation (the parameters and the model's values), tagged with
    `BodyTargets.key`; lines with the same key are replayed."""

    def __init__(self, path: Path, key: str, restart: bool = False):
        self.path, self.key = path, key
        self.cache: dict[tuple, dict] = {}
        if restart and path.exists():
            path.unlink()
        if path.exists():
            for line in path.read_text().splitlines():
                try:
                    rec = json.loads(line)
                except ValueError:
                    continue  # a torn last line
                if rec.get("key") == key:
                    self.cache[self._k(rec["u"])] = rec
            if self.cache and not path.read_text().endswith("\n"):
                with open(path, "a") as fh:
                    fh.write("\n")

    @staticmethod
    def _k(u) -> tuple:
        return tuple(float(f"{x:.12e}") for x in u)

    def get(self, u):
        return self.cache.get(self._k(u))

    def append(self, rec: dict) -> None:
        rec = {"key": self.key, **rec}
        with open(self.path, "a") as fh:
            fh.write(json.dumps(rec) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        self.cache[self._k(rec["u"])] = rec


@dataclass
class BodyFit:
    body: dict[str, float]
    model: dict
    errors: dict
    objective: float
    n_evaluations: int
    n_replayed: int
    converged: bool
    message: str
    start: dict[str, float]
    wall_time_s: float = 0.0


def fit_body(targets: BodyTargets, journal_path: str | Path | None = None, restart: bool = False,
             progress: bool = True) -> BodyFit:
    """Nelder-Mead (scipy, bounded) over log(parameter) of the eight body fields; see the module docstring."""
    from scipy.optimize import minimize

    from .progress import progress_bar

    t0 = time.perf_counter()
    start = {**body_of(targets.params.lattice), **targets.start}
    for k, v in start.items():
        if v <= 0:
            raise ScenarioError(f"tire.lattice.{k}", f"must be > 0 to start the fit, got {v!r}")
    names = targets.parameters
    p0 = np.array([start[k] for k in names])
    journal = EvalJournal(Path(journal_path), targets.key, restart) if journal_path else None
    bar = progress_bar(targets.max_evaluations, "fit-body") if progress else None
    stats = {"n": 0, "replayed": 0, "best": (math.inf, None)}

    def evaluate(u):
        u = np.asarray(u, float)
        stats["n"] += 1
        rec = journal.get(u) if journal else None
        if rec is None:
            body = {**start, **dict(zip(names, (p0 * np.exp(u)).tolist()))}
            try:
                model = model_values(with_body(targets.params, body), targets)
            except Exception as exc:  # a parameter set the tire refuses, or a run that blows up
                model = {"failed": f"{type(exc).__name__}: {exc}"}
            rec = {"u": u.tolist(), "body": body, "model": model}
            if journal:
                journal.append(rec)
        else:
            stats["replayed"] += 1
        if bar is not None:
            bar.update()
        # The journal keeps model values only: errors follow the current targets and weights.
        if "failed" in rec["model"]:
            err, f = {"failed": rec["model"]["failed"]}, 1e6
        else:
            err = relative_errors(rec["model"], targets)
            f = objective(err, targets)
        if f < stats["best"][0]:
            stats["best"] = (f, {**rec, "errors": err, "objective": f})
        return f

    lim = math.log(targets.bounds_factor)
    n = len(names)
    simplex = np.vstack([np.zeros(n), targets.initial_step * np.eye(n)])
    try:
        res = minimize(evaluate, np.zeros(n), method="Nelder-Mead", bounds=[(-lim, lim)] * n,
                       options={"initial_simplex": np.clip(simplex, -lim, lim), "maxfev": targets.max_evaluations,
                                "xatol": targets.xatol, "fatol": targets.fatol})
        converged, message = bool(res.success), str(res.message)
    finally:
        if bar is not None:
            bar.close()
    best = stats["best"][1]
    return BodyFit(best["body"], best["model"], best["errors"], best["objective"], stats["n"], stats["replayed"],
                   converged, message, start, time.perf_counter() - t0)


# -- outputs -----------------------------------------------------------------------
def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    raise TypeError(v)


def params_toml(fit: BodyFit, targets: BodyTargets, source: str) -> str:
    """A `[tire]` table (the targets' own keys) with the fitted `[tire.lattice]` and the residuals as comments."""
    lines = [f"# Body parameters fitted by `mjtire fit-body {source}` (Nelder-Mead, {fit.n_evaluations} evaluations,",
             f"# {'converged' if fit.converged else 'NOT converged: ' + fit.message}); objective {fit.objective:.3e}.",
             "# Relative errors against the targets:"]
    for k, e in fit.errors.items():
        text = ", ".join(f"{x:+.4f}" for x in e) if isinstance(e, list) else (f"{e:+.4f}" if isinstance(e, float) else e)
        lines.append(f"#   {k}: {text}")
    lines.append("[tire]")
    for k, v in targets.tire_table.items():
        if not isinstance(v, dict):
            lines.append(f"{k} = {_toml_value(v)}")
    lat = {**(targets.tire_table.get("lattice") or {}), **fit.body}
    lines.append("")
    lines.append("[tire.lattice]")
    for k, v in lat.items():
        lines.append(f"{k} = {_toml_value(v)}")
    for sub, table in targets.tire_table.items():
        if isinstance(table, dict) and sub != "lattice":
            lines += ["", f"[tire.{sub}]"] + [f"{k} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def fit_body_main(args) -> int:
    """The `mjtire fit-body` verb."""
    targets = load_targets(args.targets)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    stem = out.with_suffix("")
    fit = fit_body(targets, journal_path=f"{stem}_journal.jsonl", restart=bool(args.restart))
    write_text_atomic(out, params_toml(fit, targets, Path(args.targets).name))
    write_json_atomic(f"{stem}_fit.json", {
        "name": targets.name, "targets": targets.values, "loads_N": targets.loads_N, "speed_mps": targets.speed_mps,
        "weights": targets.weights, "model": fit.model, "relative_errors": fit.errors, "objective": fit.objective,
        "start": fit.start, "fitted": fit.body, "n_evaluations": fit.n_evaluations, "n_replayed": fit.n_replayed,
        "converged": fit.converged, "message": fit.message, "wall_time_s": fit.wall_time_s})
    worst = max((abs(x) for e in fit.errors.values() for x in (e if isinstance(e, list) else [e])
                 if isinstance(x, float)), default=float("nan"))
    print(f"{out}: {fit.n_evaluations} evaluations ({fit.n_replayed} replayed), largest relative error "
          f"{worst:.4f}, {fit.wall_time_s:.1f} s")
    if not fit.converged:
        print(f"error: fit-body did not converge ({fit.message}); the best point so far is in {out}", file=sys.stderr)
        return 2
    return 0
