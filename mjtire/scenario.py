"""Scenario files (TOML): loading, `--set` overrides, and the shared tables.

Every scenario has a top-level `kind` ("sweep", "vehicle" or "car") and the tables
`[tire]` (preset, or size such as "225/45 R17" with optional inflation_Pa;
fidelity "full" or "fast"; temperature_C, and optionally dt_s, body_substeps, mirror_rows and sub-tables lattice /
tread overriding the preset or size), `[footprint]` (shape,
width_m, pressure_Pa, trapezoid_ratio, inlet_gradient, pressure_map_csv)
and `[friction]` (compound or branches_csv, D_m, r0_over_D).  Paths are
relative to the scenario file.  Each kind adds its own tables (see
`mjtire.sweep` and `mjtire.vehicle`).

Errors are `ScenarioError(field, problem)`: the CLI prints one line and
exits with status 2.  `read_scenario(path, overrides)` reads a file, applies
the overrides and runs the value checks of `mjtire.limits` (finite floats,
the documented ranges) before anything is built.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

from .io import read_text_file
from .limits import ScenarioError, check_footprint_width, check_mesh, check_scenario
from .params import (
    FIDELITIES,
    PRESETS,
    FootprintParams,
    FrictionParams,
    LatticeParams,
    ParameterError,
    TireParams,
    TreadParams,
    tire_from_size,
)

REPO_ROOT = Path(__file__).resolve().parent.parent
SCENARIO_DIR = REPO_ROOT / "scenarios"
MODELS_DIR = REPO_ROOT / "models"


def load_toml(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    try:
        return tomllib.loads(read_text_file(path, "scenario"))
    except ParameterError as exc:
        raise ScenarioError(exc.field, exc.problem) from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("scenario", f"{path}: not valid TOML ({exc})") from None


def read_scenario(path: str | Path, overrides: list[str] = ()) -> dict[str, Any]:
    """A scenario file with its `--set` overrides applied and the value checks of
    `mjtire.limits` passed (finite floats, documented ranges)."""
    data = apply_overrides(load_toml(path), list(overrides))
    check_scenario(data)
    return data


def parse_override(text: str) -> tuple[list[str], Any]:
    """'a.b.c=value' -> (['a', 'b', 'c'], value); value read as TOML, else a string."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise ScenarioError("--set", f"expected key=value with a dotted key, got {text!r}")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key.split("."), value


def apply_overrides(data: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """A copy of `data` with each 'dotted.key=value' set (tables created as needed)."""
    data = copy.deepcopy(data)
    for text in overrides:
        path, value = parse_override(text)
        node = data
        for i, part in enumerate(path[:-1]):
            nxt = node.setdefault(part, {})
            if not isinstance(nxt, dict):
                raise ScenarioError(".".join(path[:i + 1]), "is a value, not a table")
            node = nxt
        node[path[-1]] = value
    return data


def check_keys(table: Any, allowed: set[str], where: str) -> dict[str, Any]:
    """The table itself, after checking it is a table with only allowed keys."""
    if table is None:
        return {}
    if not isinstance(table, dict):
        raise ScenarioError(where, "must be a table")
    for key in table:
        if key not in allowed:
            raise ScenarioError(f"{where}.{key}", f"unknown key (known: {', '.join(sorted(allowed))})")
    return table


def resolve_path(value: str, base_dir: Path, field: str, search: Path | None = None) -> Path:
    """A user path relative to the scenario file (or, failing that, to `search`)."""
    if not isinstance(value, str) or not value:
        raise ScenarioError(field, "must be a path string")
    p = Path(value)
    candidates = [p] if p.is_absolute() else [base_dir / p] + ([search / p] if search else [])
    for c in candidates:
        if c.is_dir():
            raise ScenarioError(field, f"{value} is a directory, not a file")
        if c.exists():
            return c.resolve()
    raise ScenarioError(field, f"no such file: {value}")


def tire_params(data: dict[str, Any], base_dir: Path, check_temperature: bool = True) -> TireParams:
    """TireParams from the scenario's [tire], [footprint] and [friction] tables.  A T0 outside the
    friction branches' temperatures is a ScenarioError on tire.temperature_C unless
    check_temperature is False (a run with the heat on: the tire then starts from
    [thermal] initial_C on its compound, which `thermal_setup.check_start` checks)."""
    tire = dict(check_keys(data.get("tire"), {"preset", "size", "inflation_Pa", "fidelity", "temperature_C", "dt_s",
                                              "body_substeps", "mirror_rows", "lattice", "tread",
                                              "radial_stiffness_N_per_m", "radial_damping_Ns_per_m"}, "tire"))
    fidelity = tire.pop("fidelity", "full")
    if fidelity not in FIDELITIES:
        raise ScenarioError("tire.fidelity", f"must be one of {', '.join(FIDELITIES)}, got {fidelity!r}")
    preset = tire.pop("preset", None)
    size, inflation = tire.pop("size", None), tire.pop("inflation_Pa", None)
    if size is not None:
        if preset is not None:
            raise ScenarioError("tire.size", "give tire.preset or tire.size, not both")
        if inflation is not None:
            number(inflation, "tire.inflation_Pa", 1e4, 2e6)
        if not isinstance(size, str):
            raise ScenarioError("tire.size", f"must be a string such as '205/55 R16', got {size!r}")
        try:
            base = tire_from_size(size, inflation_Pa=None if inflation is None else float(inflation))
        except ParameterError as exc:
            raise ScenarioError("tire." + exc.field.split(".")[-1] if exc.field.startswith("tire.") else "tire.size",
                                exc.problem) from None
    else:
        if inflation is not None:
            raise ScenarioError("tire.inflation_Pa", "is only for tire.size (a preset has its own)")
        preset = "passenger" if preset is None else preset
        if preset not in PRESETS:
            raise ScenarioError("tire.preset", f"unknown preset {preset!r} (known: {', '.join(PRESETS)})")
        base = PRESETS[preset]()
    base = FIDELITIES[fidelity](base)
    fric = dict(check_keys(data.get("friction"), {"compound", "branches_csv", "D_m", "r0_over_D"}, "friction"))
    if "temperature_C" in tire:
        fric["temperature_C"] = tire.pop("temperature_C")
    if fric.get("branches_csv"):
        fric["branches_csv"] = str(resolve_path(fric["branches_csv"], base_dir, "friction.branches_csv"))
    foot = dict(check_keys(data.get("footprint"), {f for f in FootprintParams.__dataclass_fields__}, "footprint"))
    if foot.get("pressure_map_csv"):
        foot["pressure_map_csv"] = str(resolve_path(foot["pressure_map_csv"], base_dir, "footprint.pressure_map_csv"))
    lattice = check_keys(tire.pop("lattice", None), set(LatticeParams.__dataclass_fields__), "tire.lattice")
    tread = check_keys(tire.pop("tread", None), set(TreadParams.__dataclass_fields__), "tire.tread")
    merged = {
        "lattice": {**base.lattice.to_dict(), **lattice},
        "tread": {**base.tread.to_dict(), **tread},
        "friction": {**base.friction.to_dict(), **check_keys(fric, set(FrictionParams.__dataclass_fields__), "friction")},
        "footprint": {**base.footprint.to_dict(), **foot},
        # The preset's or size's own steps and radial spring, unless the table overrides them.
        **{k: getattr(base, k) for k in ("dt_s", "body_substeps", "mirror_rows", "radial_stiffness_N_per_m",
                                         "radial_damping_Ns_per_m")},
    }
    try:
        params = TireParams.from_dict({**merged, **tire})
    except ParameterError as exc:
        field = exc.field
        field = "tire.temperature_C" if field == "friction.temperature_C" else field
        field = field if field.split(".")[0] in ("friction", "footprint", "tire") else "tire." + field
        raise ScenarioError(field, exc.problem) from None
    # Build the friction law and footprint now, so that a bad file fails here.
    from .footprint import footprint_geometry
    from .friction import FrictionLaw

    try:
        FrictionLaw.from_params(params.friction)
    except ParameterError as exc:
        if exc.field != "friction.temperature_C":
            raise
        if check_temperature:
            raise ScenarioError("tire.temperature_C", exc.problem) from None
    footprint_geometry(params.footprint, params.lattice)
    check_footprint_width(params)
    check_mesh(params)
    return params


def number(value: Any, field: str, minimum: float | None = None, maximum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(field, f"must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ScenarioError(field, f"must be a finite number, got {value!r}")
    if minimum is not None and v < minimum:
        raise ScenarioError(field, f"must be >= {minimum}, got {value!r}")
    if maximum is not None and v > maximum:
        raise ScenarioError(field, f"must be <= {maximum}, got {value!r}")
    return v


def number_list(value: Any, field: str, minimum: float | None = None, maximum: float | None = None) -> list[float]:
    """A number, a list of numbers, or {start, stop, num} (inclusive, evenly spaced)."""
    if isinstance(value, dict):
        check_keys(value, {"start", "stop", "num"}, field)
        for key in ("start", "stop", "num"):
            if key not in value:
                raise ScenarioError(f"{field}.{key}", "is required")
        start, stop = number(value["start"], f"{field}.start"), number(value["stop"], f"{field}.stop")
        num = value["num"]
        if not isinstance(num, int) or isinstance(num, bool) or num < 1:
            raise ScenarioError(f"{field}.num", f"must be a positive integer, got {num!r}")
        vals = [start + (stop - start) * i / (num - 1) for i in range(num)] if num > 1 else [start]
    elif isinstance(value, list):
        if not value:
            raise ScenarioError(field, "must not be empty")
        vals = [number(v, f"{field}[{i}]") for i, v in enumerate(value)]
    else:
        vals = [number(value, field)]
    for i, v in enumerate(vals):
        number(v, field if len(vals) == 1 else f"{field}[{i}]", minimum, maximum)
    return vals


def scenario_kind(data: dict[str, Any]) -> str:
    kind = data.get("kind")
    if kind not in ("sweep", "vehicle", "car", "parking", "transient"):
        raise ScenarioError("kind", f"must be 'sweep', 'vehicle', 'car', 'parking' or 'transient', got {kind!r}")
    return kind
