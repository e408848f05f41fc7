"""The cold-hot rubber friction law (MODEL.md section 2).

    mu(v, r) = mu_cold(v, T0) exp(-r / r0) + mu_hot(v, T0) (1 - exp(-r / r0))

`Branches` holds mu_cold and mu_hot against log10 of the sliding speed at
one or more background temperatures T0, loaded from a CSV file:

- lines starting with ``#`` are comments; ``# key = value`` lines give
  metadata: ``D_m`` (macroasperity diameter, m), ``T_ref_C``, ``wlf_C1``,
  ``wlf_C2`` (WLF shift used when the file has one temperature), ``source``;
- a header ``T_C,v_mps,mu_cold,mu_hot`` then rows: background temperature
  (C), sliding speed (m/s, increasing within each temperature, > 0), and the
  two branches.  Several temperatures may be given as blocks of rows;
- or, with the contact pressure (the theory's nominal pressure sigma0), a
  header ``T_C,p_Pa,v_mps,mu_cold,mu_hot``: a full grid of blocks, every
  temperature at every pressure (Pa, > 0), and a metadata line
  ``# D_m_at_p_Pa = p1:D1, p2:D2, ...`` giving the macroasperity diameter
  at each pressure (else ``D_m`` at all).  A file without the pressure
  column means friction independent of pressure, exactly as before.

At a temperature between blocks the branches are interpolated linearly in T
(at fixed log10 v); outside them the law refuses (ParameterError on
friction.temperature_C: several blocks carry their compound's own shift, and a
generic one beyond them would invent friction).  A single block is shifted
with WLF, log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref), so mu(v, T) =
mu(v a_T, T_ref).  Below the table's lowest speed mu falls linearly to zero
at v = 0 (rubber friction is viscous there), above it it is held constant.

`FrictionLaw` resamples the branches at one T0 onto a uniform log10 v grid:
the kernels below then evaluate mu with one multiply and a lookup.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._jit import njit
from ._pchip import pchip, pchip_into
from .io import read_text_file, write_text_atomic
from .params import FrictionParams, ParameterError

DATA_DIR = Path(__file__).parent / "data"

# Placeholder passenger compound at T_ref = 80 C (the default until mjtire.theory
# derived one; still shipped as compound "placeholder").  It has the published
# shape: equal branches below 1e-3 m/s, hot below cold above, hot maximum 1.10
# at 0.032 m/s.  D = 10 mm puts the default tire's mu-slip peak (27 m/s, 80 C,
# 2000 N, 0.1 MPa, rectangle) at 1.14, s = 0.05.
PLACEHOLDER = dict(base=0.35, amplitude=1.6, centre_log10v=0.0, width_decades=1.5,
                   hot_onset_log10v=-3.0, hot_scale_decades=2.0, hot_power=4.25, hot_ratio_fast=0.34,
                   T_ref_C=80.0, wlf_C1=12.0, wlf_C2=120.0, D_m=0.010)


def placeholder_branches_at_ref(log10_v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mu_cold, mu_hot) of the placeholder compound at its T_ref (80 C)."""
    p = PLACEHOLDER
    x = np.asarray(log10_v, dtype=float)
    cold = p["base"] + p["amplitude"] * np.exp(-0.5 * ((x - p["centre_log10v"]) / p["width_decades"]) ** 2)
    z = np.clip(x - p["hot_onset_log10v"], 0.0, None)
    ratio = 1.0 - (1.0 - p["hot_ratio_fast"]) * (1.0 - np.exp(-((z / p["hot_scale_decades"]) ** p["hot_power"])))
    return cold, cold * ratio


def wlf_log10_shift(T_C: float, T_ref_C: float, C1: float, C2: float) -> float:
    """log10 a_T of the WLF equation: mu(v, T) = mu(v a_T, T_ref)."""
    dT = T_C - T_ref_C
    if C2 + dT <= 1.0:
        raise ParameterError("friction.temperature_C", f"{T_C} C is below the WLF range (T_ref - C2 = {T_ref_C - C2} C)")
    return -C1 * dT / (C2 + dT)


@dataclass(frozen=True)
class Branches:
    """mu_cold and mu_hot tables: `temperatures_C` (nT,), `log10_v` (nv,), arrays (nT, nv);
    with `pressures_Pa` (nP,, increasing) the arrays are (nT, nP, nv) and
    `D_at_p_m` (nP,) gives D at each pressure (None: `D_m` at all)."""

    temperatures_C: np.ndarray
    log10_v: np.ndarray
    mu_cold: np.ndarray
    mu_hot: np.ndarray
    D_m: float | None = None
    T_ref_C: float | None = None
    wlf_C1: float | None = None
    """WLF constants that shift a one-temperature table to others (None: the placeholder's)."""
    wlf_C2: float | None = None
    source: str = ""
    pressures_Pa: np.ndarray | None = None
    D_at_p_m: np.ndarray | None = None

    def at(self, T_C: float) -> tuple[np.ndarray, np.ndarray]:
        """(mu_cold, mu_hot) on `log10_v` at background temperature T_C: (nv,),
        or (nP, nv) with pressures."""
        T = self.temperatures_C
        if len(T) > 1 and not T[0] <= T_C <= T[-1]:
            # Tables over temperature carry their own shift; a generic one beyond them would
            # invent friction (the default compound at 20 C by WLF: glassy by its own shift).
            raise ParameterError("friction.temperature_C", f"{T_C:g} C lies outside the friction branches' "
                                 f"range {T[0]:g}..{T[-1]:g} C (the tire does not extrapolate them; compound "
                                 f"passenger_wide is tabulated at -10..300 C)")
        if len(T) > 1:
            k = min(int(np.searchsorted(T, T_C, side="right")) - 1, len(T) - 2)
            w = (T_C - T[k]) / (T[k + 1] - T[k])
            return ((1 - w) * self.mu_cold[k] + w * self.mu_cold[k + 1],
                    (1 - w) * self.mu_hot[k] + w * self.mu_hot[k + 1])
        k = int(np.argmin(np.abs(T - T_C)))
        C1 = PLACEHOLDER["wlf_C1"] if self.wlf_C1 is None else self.wlf_C1
        C2 = PLACEHOLDER["wlf_C2"] if self.wlf_C2 is None else self.wlf_C2
        shift = wlf_log10_shift(T_C, T[k], C1, C2)
        # mu(v, T) = mu_T[k](v a_T): sample the table at log10 v + shift.
        x = self.log10_v + shift
        if self.pressures_Pa is not None:
            return (np.array([np.interp(x, self.log10_v, row) for row in self.mu_cold[k]]),
                    np.array([np.interp(x, self.log10_v, row) for row in self.mu_hot[k]]))
        return (np.interp(x, self.log10_v, self.mu_cold[k]), np.interp(x, self.log10_v, self.mu_hot[k]))

    def at_each(self, temperatures_C) -> tuple[np.ndarray, np.ndarray]:
        """`at` at each of several temperatures, stacked: (n, nv) or (n, nP, nv), the same
        values (a table over temperature is blended for all of them at once: a T0 field's
        311 temperatures took 3 ms one by one)."""
        T, t = self.temperatures_C, np.asarray(temperatures_C, dtype=float).ravel()
        if len(T) < 2 or self.pressures_Pa is not None:
            cold, hot = zip(*(self.at(x) for x in t.tolist()))
            return np.array(cold), np.array(hot)
        outside = ~((T[0] <= t) & (t <= T[-1]))
        if outside.any():
            self.at(float(t[outside][0]))  # its error
        k = np.minimum(np.searchsorted(T, t, side="right") - 1, len(T) - 2)
        w = ((t - T[k]) / (T[k + 1] - T[k]))[:, None]
        return (1 - w) * self.mu_cold[k] + w * self.mu_cold[k + 1], (1 - w) * self.mu_hot[k] + w * self.mu_hot[k + 1]

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write atomically in the documented format."""
        lines = [f"# source = {self.source}" if self.source else "# mjtire branches"]
        for key in ("D_m", "T_ref_C", "wlf_C1", "wlf_C2"):
            if getattr(self, key) is not None:
                lines.append(f"# {key} = {float(getattr(self, key))!r}")
        if self.pressures_Pa is None:
            lines.append("T_C,v_mps,mu_cold,mu_hot")
            for i, T in enumerate(self.temperatures_C):
                for x, c, h in zip(self.log10_v, self.mu_cold[i], self.mu_hot[i]):
                    lines.append(f"{T:g},{10 ** x:.6e},{c:.6f},{h:.6f}")
        else:
            if self.D_at_p_m is not None:
                pairs = ", ".join(f"{p!r}:{float(d)!r}" for p, d in zip(map(float, self.pressures_Pa), self.D_at_p_m))
                lines.append(f"# D_m_at_p_Pa = {pairs}")
            lines.append("T_C,p_Pa,v_mps,mu_cold,mu_hot")
            for i, T in enumerate(self.temperatures_C):
                for ip, p in enumerate(self.pressures_Pa):
                    for x, c, h in zip(self.log10_v, self.mu_cold[i, ip], self.mu_hot[i, ip]):
                        lines.append(f"{T:g},{float(p)!r},{10 ** x:.6e},{c:.6f},{h:.6f}")
        write_text_atomic(path, "\n".join(lines) + "\n")


def load_branches(path: str | os.PathLike) -> Branches:
    """Read a branches CSV (format in the module docstring); errors name the line.

    A text read before is not parsed again (a car's setup reads its compound a dozen
    times, 3 ms each): the same Branches comes back, its arrays read-only.  The cache
    is keyed by the file's whole text, so an edited file is always read afresh."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError("friction.branches_csv", f"no such file: {path}")
    return _branches_of(read_text_file(path, "friction.branches_csv"), str(path))


@functools.lru_cache(maxsize=16)
def _branches_of(text: str, name: str) -> Branches:
    """`load_branches`' parse of a file's text (`name`: its path, for messages and `source`)."""
    b = _parse_branches(text, Path(name))
    for a in (b.temperatures_C, b.log10_v, b.mu_cold, b.mu_hot, b.pressures_Pa, b.D_at_p_m):
        if a is not None:
            a.flags.writeable = False
    return b


def _parse_branches(text: str, path: Path) -> Branches:
    # numpy's parser reads a good file in a tenth of the time of the line-by-line check, which
    # reads a file that numpy refuses or whose numbers are out of range (and names its line).
    parsed = _parse_fast(text)
    meta, header, data = parsed if parsed is not None else _parse_checked(path, text)
    fl = lambda k: float(meta[k]) if k in meta else None  # noqa: E731
    if header == _HEADER_P:
        return _pressure_branches(path, data, meta, fl)
    temps = np.unique(data[:, 0])
    grid = np.log10(data[data[:, 0] == temps[0], 1])
    if len(grid) < 2:
        raise ParameterError("friction.branches_csv", f"{path}: need at least 2 speeds per temperature, got {len(grid)}")
    if np.any(np.diff(grid) <= 0):
        raise ParameterError("friction.branches_csv", f"{path}: v_mps must increase within each temperature")
    cold, hot = [], []
    for T in temps:
        block = data[data[:, 0] == T]
        x = np.log10(block[:, 1])
        if np.any(np.diff(x) <= 0):
            raise ParameterError("friction.branches_csv", f"{path}: v_mps must increase within T = {T:g} C")
        cold.append(np.interp(grid, x, block[:, 2]))
        hot.append(np.interp(grid, x, block[:, 3]))
    try:
        return Branches(temps, grid, np.array(cold), np.array(hot), D_m=fl("D_m"), T_ref_C=fl("T_ref_C"),
                        wlf_C1=fl("wlf_C1"), wlf_C2=fl("wlf_C2"), source=meta.get("source", str(path)))
    except ValueError as exc:
        raise ParameterError("friction.branches_csv", f"{path}: bad metadata: {exc}") from None


def _meta(line: str, meta: dict[str, str]) -> None:
    """A '# key = value' line's pair into meta (other comments are ignored)."""
    if "=" in line:
        key, _, value = line[1:].partition("=")
        meta[key.strip()] = value.strip()


def _parse_fast(text: str) -> tuple[dict[str, str], list[str], np.ndarray] | None:
    """(meta, header, rows) of a well-formed branches CSV; None for anything else."""
    meta: dict[str, str] = {}
    lines = text.splitlines()
    header, body = None, len(lines)
    for i, raw in enumerate(lines):
        line = raw.strip()
        if line.startswith("#"):
            _meta(line, meta)
        elif line:
            header, body = [c.strip() for c in line.split(",")], i + 1
            break
    if header not in (_HEADER, _HEADER_P):
        return None
    rows = []
    for raw in lines[body:]:
        line = raw.strip()
        if line.startswith("#"):
            _meta(line, meta)
        elif line:
            rows.append(line)
    try:
        data = np.loadtxt(rows, delimiter=",", comments=None, ndmin=2) if rows else None
    except ValueError:
        return None
    if data is None or data.shape[1] != len(header) or not np.all(np.isfinite(data)):
        return None
    v, c, h = data[:, -3], data[:, -2], data[:, -1]
    if not (np.all(v > 0) and np.all(c >= 0) and np.all(h >= 0)) or (header == _HEADER_P and not np.all(data[:, 1] > 0)):
        return None
    return meta, header, data


def _parse_checked(path: Path, text: str) -> tuple[dict[str, str], list[str], np.ndarray]:
    """(meta, header, rows), checking each line; raises naming the first bad one."""
    meta: dict[str, str] = {}
    rows: list[tuple[float, ...]] = []
    header: list[str] | None = None
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            _meta(line, meta)
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            if cells not in (_HEADER, _HEADER_P):
                raise ParameterError("friction.branches_csv", f"{path}:{n}: header must be {','.join(_HEADER)} "
                                     f"or {','.join(_HEADER_P)}")
            header = cells
            continue
        try:
            values = tuple(float(x) for x in cells)
        except ValueError:
            values = ()
        if len(values) != len(header):
            raise ParameterError("friction.branches_csv", f"{path}:{n}: expected {len(header)} numbers, got {line!r}")
        v, c, h = values[-3:]
        if not (v > 0 and c >= 0 and h >= 0 and all(map(math.isfinite, values))):
            raise ParameterError("friction.branches_csv", f"{path}:{n}: need v > 0 and mu >= 0, got {line!r}")
        if header == _HEADER_P:
            if not values[1] > 0:
                raise ParameterError("friction.branches_csv", f"{path}:{n}: p_Pa must be > 0, got {line!r}")
        rows.append(values)
    if not rows:
        raise ParameterError("friction.branches_csv", f"{path}: no data rows")
    return meta, header, np.array(rows)


_HEADER = ["T_C", "v_mps", "mu_cold", "mu_hot"]
_HEADER_P = ["T_C", "p_Pa", "v_mps", "mu_cold", "mu_hot"]


def _pressure_branches(path: Path, data: np.ndarray, meta: dict, fl) -> Branches:
    """The pressure form: every temperature at every pressure (a full grid), each
    block's speeds increasing; resampled onto the first block's speeds."""
    temps = np.unique(data[:, 0])
    pressures = np.unique(data[:, 1])
    first = data[(data[:, 0] == temps[0]) & (data[:, 1] == pressures[0])]
    grid = np.log10(first[:, 2])
    cold = np.empty((len(temps), len(pressures), len(grid)))
    hot = np.empty_like(cold)
    for i, T in enumerate(temps):
        for ip, p in enumerate(pressures):
            block = data[(data[:, 0] == T) & (data[:, 1] == p)]
            if len(block) < 2:
                raise ParameterError("friction.branches_csv", f"{path}: not a full grid: T = {T:g} C has "
                                     f"{'no' if len(block) == 0 else 'one'} row at p = {p:g} Pa")
            x = np.log10(block[:, 2])
            if np.any(np.diff(x) <= 0):
                raise ParameterError("friction.branches_csv",
                                     f"{path}: v_mps must increase within T = {T:g} C, p = {p:g} Pa")
            cold[i, ip] = np.interp(grid, x, block[:, 3])
            hot[i, ip] = np.interp(grid, x, block[:, 4])
    D_at_p = None
    if "D_m_at_p_Pa" in meta:
        try:
            pairs = dict(tuple(float(x) for x in item.split(":")) for item in meta["D_m_at_p_Pa"].split(","))
        except ValueError:
            raise ParameterError("friction.branches_csv", f"{path}: D_m_at_p_Pa must read 'p:D, p:D, ...'") from None
        missing = [p for p in pressures if p not in pairs]
        if missing or not all(d > 0 and math.isfinite(d) for d in pairs.values()):
            raise ParameterError("friction.branches_csv", f"{path}: D_m_at_p_Pa needs a positive D at every "
                                 f"pressure (missing {', '.join(f'{p:g}' for p in missing) or 'none'})")
        D_at_p = np.array([pairs[p] for p in pressures])
    try:
        return Branches(temps, grid, cold, hot, D_m=fl("D_m"), T_ref_C=fl("T_ref_C"), wlf_C1=fl("wlf_C1"),
                        wlf_C2=fl("wlf_C2"), source=meta.get("source", str(path)), pressures_Pa=pressures,
                        D_at_p_m=D_at_p)
    except ValueError as exc:
        raise ParameterError("friction.branches_csv", f"{path}: bad metadata: {exc}") from None


def placeholder_branches() -> Branches:
    """The placeholder compound, tabulated at 20..100 C by its WLF shift."""
    p = PLACEHOLDER
    x = np.linspace(-8.0, math.log10(50.0), 196)
    cold, hot = [], []
    temps = np.array([20.0, 40.0, 60.0, 80.0, 100.0])
    for T in temps:
        shift = wlf_log10_shift(T, p["T_ref_C"], p["wlf_C1"], p["wlf_C2"])
        # Viscoelasticity shifts with T; the flash-heating onset (~1e-3 m/s,
        # where heat diffuses away from the asperities) is thermal and stays.
        c_shifted, _ = placeholder_branches_at_ref(x + shift)
        c_ref, h_ref = placeholder_branches_at_ref(x)
        cold.append(c_shifted)
        hot.append(c_shifted * h_ref / c_ref)
    return Branches(temps, x, np.array(cold), np.array(hot), D_m=p["D_m"], T_ref_C=p["T_ref_C"],
                    wlf_C1=p["wlf_C1"], wlf_C2=p["wlf_C2"], source="mjtire placeholder passenger compound")


# Shipped compounds: name -> branches file in mjtire/data.
COMPOUNDS = {
    "passenger": "theory/passenger_asphalt.csv",  # derived by mjtire.theory (docs/theory.md)
    "passenger_p": "theory/passenger_asphalt_p.csv",  # the same over nominal pressure 0.05-1 MPa
    "passenger_wide": "theory/passenger_wide_asphalt.csv",  # WLF from T_g, -10..140 C: the heat model's default
    "placeholder": "placeholder.csv",  # the published shape, before the theory (PLACEHOLDER)
}


def compound_path(name: str) -> Path:
    """The branches file of a shipped compound (see COMPOUNDS)."""
    if name not in COMPOUNDS:
        raise ParameterError("friction.compound", f"unknown compound {name!r} (known: {', '.join(COMPOUNDS)})")
    return DATA_DIR / COMPOUNDS[name]


# Uniform log10 v grid of the resampled tables used by the kernels.
GRID_LOG10_V_MIN = -8.0
GRID_LOG10_V_MAX = 2.0
GRID_N = 801


def table_kink(table: np.ndarray, dlog10v: float) -> np.ndarray:
    """(..., n): per cell of each (2, n) table of `table` (..., 2, n), the largest
    change of d mu / d ln v at its two ends, over both branches (for the
    residual bound in `sliding_speed`)."""
    t = np.ascontiguousarray(table, dtype=np.float64)
    kink = np.zeros(t.shape[:-2] + t.shape[-1:])
    _kinks_into(t.reshape(-1, 2, t.shape[-1]), dlog10v * math.log(10.0), kink.reshape(-1, t.shape[-1]))
    return kink


@njit(fastmath=False)  # true divisions: the same bits as numpy's
def _kinks_into(tables, dln_v, kinks):
    # Compiled: a T0 field's 300 laws took 40 us each in numpy.
    n = tables.shape[2]
    for t in range(tables.shape[0]):
        # Each cell's slope, per branch, computed once: the right one at node i is the left at i + 1.
        left0 = (tables[t, 0, 1] - tables[t, 0, 0]) / dln_v
        left1 = (tables[t, 1, 1] - tables[t, 1, 0]) / dln_v
        for i in range(1, n - 1):  # the inner nodes: the slope's jump there
            right0 = (tables[t, 0, i + 1] - tables[t, 0, i]) / dln_v
            right1 = (tables[t, 1, i + 1] - tables[t, 1, i]) / dln_v
            jump = max(max(0.0, abs(right0 - left0)), abs(right1 - left1))
            kinks[t, i - 1] = max(kinks[t, i - 1], jump)  # cell i - 1's right end is node i
            kinks[t, i] = max(kinks[t, i], jump)  # cell i's left end is node i
            left0, left1 = right0, right1


# Resampled pressure grid: this many nodes per interval of the file's, uniform in ln p.
PRESSURE_REFINE = 4

_GRID = np.linspace(GRID_LOG10_V_MIN, GRID_LOG10_V_MAX, GRID_N)
_GRID_STEP = float(_GRID[1] - _GRID[0])


def _on_grid(log10_v: np.ndarray, cold: np.ndarray, hot: np.ndarray) -> np.ndarray:
    """(..., 2, GRID_N): branches (..., n_v) on the file's log10_v resampled onto
    the kernels' uniform grid, held at the file's end values beyond it.
    Monotone cubic (PCHIP) between the file's points: no kinks at its nodes,
    so the implicit friction solve converges in two or three steps."""
    x = np.clip(_GRID, log10_v[0], log10_v[-1])
    # Written in place, in the kernels' C order (a T0 field's 311 laws are 4 MB: numpy's
    # temporaries, the branches' stack and its copy took 8-17 ms of a run's start).
    out = np.empty(cold.shape[:-1] + (2, GRID_N))
    rows = out.reshape(-1, 2, GRID_N)
    for b, branch in enumerate((cold, hot)):
        pchip_into(log10_v, branch.reshape(-1, branch.shape[-1]).T, x, rows[:, b, :].T)
    return out


@dataclass(frozen=True)
class FrictionLaw:
    """The cold-hot law at one background temperature, ready for the kernels.

    `table` has shape (2, GRID_N): mu_cold and mu_hot on a uniform log10 v
    grid from GRID_LOG10_V_MIN with step `dlog10v`.  r0_m = r0_over_D * D_m.

    With branches over pressure, `p_tables` (n_p, 2, GRID_N) holds the law at
    n_p pressures uniform in ln p from `ln_p_min` in steps `dln_p`, and
    `p_r0_m` (n_p,) the slid-distance scale 0.2 D(p) at each; the kernels
    interpolate linearly in ln p between them (PCHIP-resampled from the
    file's pressures, so the law is smooth across its nodes) and hold the end
    tables outside.  `table`, `r0_m` and `D_m` are then the law at
    `pressure_Pa`, the footprint's nominal pressure.  Without (`p_tables`
    None) the law is the same at every pressure.
    """

    table: np.ndarray
    log10v_min: float
    dlog10v: float
    r0_m: float
    D_m: float
    temperature_C: float
    p_tables: np.ndarray | None = None
    ln_p_min: float = 0.0
    dln_p: float = 1.0
    p_r0_m: np.ndarray | None = None
    pressure_Pa: float | None = None
    branches: Branches | None = field(default=None, repr=False, compare=False)
    """What the law was built from (`from_branches`; None for a hand-made table):
    with `params` and `scale` it rebuilds the law at another T0 (`at_temperature`)."""
    params: FrictionParams | None = field(default=None, repr=False, compare=False)
    scale: float = 1.0
    """The product of the `scaled` factors applied since `from_branches`."""

    kink: np.ndarray = field(init=False, repr=False, compare=False)
    """(GRID_N,): per table cell, the largest change of d mu / d ln v at its two
    ends, over both branches (for the residual bound in `sliding_speed`)."""
    p_kinks: np.ndarray | None = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "kink", table_kink(self.table, self.dlog10v))
        pk = None if self.p_tables is None else table_kink(self.p_tables, self.dlog10v)
        object.__setattr__(self, "p_kinks", pk)

    @property
    def n_pressures(self) -> int:
        return 1 if self.p_tables is None else self.p_tables.shape[0]

    @classmethod
    def from_params(cls, p: FrictionParams, pressure_Pa: float | None = None) -> FrictionLaw:
        branches = load_branches(p.branches_csv) if p.branches_csv else load_branches(compound_path(p.compound))
        return cls.from_branches(branches, p, pressure_Pa)

    @classmethod
    def from_branches(cls, branches: Branches, p: FrictionParams, pressure_Pa: float | None = None) -> FrictionLaw:
        """The law at p.temperature_C; `pressure_Pa` (the footprint's nominal
        pressure; default the middle of the table's) picks `table` of a law
        over pressure."""
        D = p.D_m if p.D_m is not None else branches.D_m
        pressures = branches.pressures_Pa
        if D is None and (pressures is None or branches.D_at_p_m is None):
            raise ParameterError("friction.D_m", "not given and the branches file has no '# D_m = ...' line")
        cold, hot = branches.at(p.temperature_C)
        if pressures is not None and (p.D_m is not None or branches.D_at_p_m is None
                                      or np.all(branches.D_at_p_m == branches.D_at_p_m[0])):
            if np.all(cold == cold[:1]) and np.all(hot == hot[:1]):
                pressures = pressures[:1]  # the same at every pressure: independent of it
        if pressures is None or len(pressures) == 1:
            if pressures is not None:  # one pressure: independent of it
                cold, hot = cold[0], hot[0]
                D = D if D is not None else float(branches.D_at_p_m[0])
            return cls._one_pressure(_on_grid(branches.log10_v, cold, hot), branches, p, D)
        # Over pressure: PCHIP in log10 v, then in ln p onto a uniform ln p grid.
        lnp = np.log(pressures)
        n_p = PRESSURE_REFINE * (len(pressures) - 1) + 1
        lnp_grid = np.linspace(lnp[0], lnp[-1], n_p)
        by_file = _on_grid(branches.log10_v, cold, hot)
        p_tables = np.ascontiguousarray(pchip(lnp, by_file, lnp_grid, axis=0))
        D_file = np.full(len(pressures), D) if (p.D_m is not None or branches.D_at_p_m is None) else branches.D_at_p_m
        D_grid = pchip(lnp, np.asarray(D_file, float), lnp_grid)
        p_r0 = p.r0_over_D * D_grid
        p_ref = float(np.exp(0.5 * (lnp[0] + lnp[-1]))) if pressure_Pa is None else float(pressure_Pa)
        ia, wp = pressure_node(math.log(p_ref), lnp_grid[0], lnp_grid[1] - lnp_grid[0], n_p)
        table = np.ascontiguousarray((1.0 - wp) * p_tables[ia] + wp * p_tables[ia + 1])
        D_ref = float((1.0 - wp) * D_grid[ia] + wp * D_grid[ia + 1])
        return cls(table, GRID_LOG10_V_MIN, _GRID_STEP, p.r0_over_D * D_ref, D_ref, p.temperature_C,
                   p_tables, float(lnp_grid[0]), float(lnp_grid[1] - lnp_grid[0]), p_r0, p_ref,
                   branches=branches, params=p)

    @classmethod
    def _one_pressure(cls, table: np.ndarray, branches: Branches, p: FrictionParams, D: float) -> FrictionLaw:
        # Below the table mu must fall to zero linearly in v; the kernel does
        # that from the grid's first point, so the table holds its lowest value.
        return cls(np.ascontiguousarray(table), GRID_LOG10_V_MIN, _GRID_STEP, p.r0_over_D * D, D, p.temperature_C,
                   branches=branches, params=p)

    def at_pressure(self, pressure_Pa: float) -> FrictionLaw:
        """This law (over pressure) as a pressure-independent one at `pressure_Pa`
        (itself when it does not depend on pressure)."""
        if self.p_tables is None:
            return self
        ia, wp = pressure_node(math.log(pressure_Pa), self.ln_p_min, self.dln_p, self.n_pressures)
        table = (1.0 - wp) * self.p_tables[ia] + wp * self.p_tables[ia + 1]
        r0 = float((1.0 - wp) * self.p_r0_m[ia] + wp * self.p_r0_m[ia + 1])
        return FrictionLaw(np.ascontiguousarray(table), self.log10v_min, self.dlog10v, r0, r0 / (self.r0_m / self.D_m),
                           self.temperature_C)

    def scaled(self, factor: float) -> FrictionLaw:
        """The same law with both branches times `factor` (a road's friction
        scale: a wet patch 0.5, ...); the sliding-distance scale r0 stays."""
        if not (isinstance(factor, (int, float)) and math.isfinite(factor) and factor > 0):
            raise ParameterError("friction_scale", f"must be a positive number, got {factor!r}")
        pt = None if self.p_tables is None else self.p_tables * float(factor)
        return dataclasses.replace(self, table=self.table * float(factor), p_tables=pt,
                                   scale=self.scale * float(factor))

    def temperature_range_C(self) -> tuple[float, float] | None:
        """The background temperatures (C) the branches tabulate, lowest and highest
        block (None: a law not built from branches).  Outside it the branches are
        only a generic WLF shift."""
        if self.branches is None:
            return None
        T = self.branches.temperatures_C
        return float(T[0]), float(T[-1])

    def at_temperature(self, temperature_C: float) -> FrictionLaw:
        """The same law (branches, D, r0/D, nominal pressure, scale) at background
        temperature `temperature_C` (C): the thermal model's T0 field."""
        if self.branches is None or self.params is None:
            raise ValueError("this FrictionLaw was not built from branches: it cannot be rebuilt at another T0")
        law = FrictionLaw.from_branches(self.branches, dataclasses.replace(self.params, temperature_C=float(temperature_C)),
                                        self.pressure_Pa)
        return law if self.scale == 1.0 else law.scaled(self.scale)

    def at_temperatures(self, temperatures_C) -> list[FrictionLaw]:
        """`at_temperature` at each of `temperatures_C`: the same laws, for a law
        independent of pressure resampled onto the grid in one go (a tire's
        T0 field of 300 nodes: 0.3 s one by one)."""
        grid = self._tables_on_temperatures(temperatures_C)
        if grid is None:
            return [self.at_temperature(T) for T in temperatures_C]
        T, tables, D = grid
        laws = [FrictionLaw._one_pressure(table, self.branches, dataclasses.replace(self.params, temperature_C=t), D)
                for table, t in zip(tables, T)]
        return laws if self.scale == 1.0 else [law.scaled(self.scale) for law in laws]

    def tables_at_temperatures(self, temperatures_C) -> tuple[np.ndarray, np.ndarray, float] | None:
        """What a tire's kernel takes of `at_temperatures`' laws, without building them:
        their tables (n_T, 2, GRID_N), kinks (n_T, GRID_N) and r0_m (one for all); None
        for a law over pressure or one not built from branches."""
        grid = self._tables_on_temperatures(temperatures_C)
        if grid is None:
            return None
        _, tables, D = grid
        if self.scale != 1.0:
            tables = tables * float(self.scale)
        return tables, table_kink(tables, self.dlog10v), self.params.r0_over_D * D

    def _tables_on_temperatures(self, temperatures_C):
        """(T, tables (n_T, 2, GRID_N) unscaled, D_m) of a pressure-independent law from
        branches at each T0, or None."""
        b, p = self.branches, self.params
        if b is None or p is None or b.pressures_Pa is not None or (p.D_m is None and b.D_m is None):
            return None
        T = [float(t) for t in temperatures_C]
        return T, _on_grid(b.log10_v, *b.at_each(T)), p.D_m if p.D_m is not None else b.D_m

    def mu(self, v_mps, r_m=np.inf, pressure_Pa: float | None = None):
        """mu(v, r) (vectorized, for tests and figures), at `pressure_Pa` for a
        law over pressure (default its nominal one)."""
        law = self if pressure_Pa is None else self.at_pressure(pressure_Pa)
        v = np.atleast_1d(np.asarray(v_mps, dtype=float))
        r = np.broadcast_to(np.asarray(r_m, dtype=float), v.shape)
        out = np.array([mu_cold_hot(vi, math.exp(-ri / law.r0_m) if math.isfinite(ri) else 0.0,
                                    law.table, law.log10v_min, law.dlog10v) for vi, ri in zip(v, r)])
        return out if np.ndim(v_mps) else float(out[0])


@njit
def pressure_node(ln_p, ln_p_min, dln_p, n_p):
    """(i, w): ln p lies a fraction w in [0, 1] from node i to node i + 1 of a
    uniform ln p grid of n_p >= 2 nodes (held at its ends)."""
    x = (ln_p - ln_p_min) / dln_p
    if not x > 0.0:  # also a zero pressure (ln p = -inf)
        return 0, 0.0
    if x >= n_p - 1:
        return n_p - 2, 1.0
    i = int(x)
    return i, x - i


@njit
def mu_branch(v, k, table, lv0, dlv):
    """Branch k (0 cold, 1 hot) at sliding speed v >= 0 (m/s)."""
    n = table.shape[1]
    if v <= 0.0:
        return 0.0
    x = (math.log10(v) - lv0) / dlv
    if x <= 0.0:
        # Linear in v below the grid: friction is a viscous damper as v -> 0.
        return table[k, 0] * v / 10.0 ** lv0
    if x >= n - 1:
        return table[k, n - 1]
    i = int(x)
    w = x - i
    return (1.0 - w) * table[k, i] + w * table[k, i + 1]


@njit
def mu_cold_hot(v, cold_weight, table, lv0, dlv):
    """mu = cold_weight mu_cold(v) + (1 - cold_weight) mu_hot(v); cold_weight = exp(-r/r0)."""
    return cold_weight * mu_branch(v, 0, table, lv0, dlv) + (1.0 - cold_weight) * mu_branch(v, 1, table, lv0, dlv)


@njit(inline="always")
def cell_of(x, n):
    """The cell of a table of n speeds at position x (`mu_and_slope`): -1 below, n - 1 above."""
    if x <= 0.0:
        return -1
    if x >= n - 1:
        return n - 1
    return int(x)


@njit(inline="always")
def mu_and_slope(x, z, cold_weight, tables, t, z_min, sx):
    """(mu, d mu / d ln v, cell) of table t of the stack `tables` at ln v = z,
    x = (z / ln 10 - lv0) / dlv its position in the table's cells and
    sx = 1 / (ln 10 dlv), for the Newton solve in ln v.  cell (`cell_of`) is
    where mu is the line mu + slope dz in z: an interior cell, or n - 1 above
    the table (constant); -1 below it, where mu is linear in v."""
    n = tables.shape[2]
    i = cell_of(x, n)
    if i < 0:
        mu0 = cold_weight * tables[t, 0, 0] + (1.0 - cold_weight) * tables[t, 1, 0]
        m = mu0 * math.exp(z - z_min)
        return m, m, i
    if i == n - 1:
        return cold_weight * tables[t, 0, i] + (1.0 - cold_weight) * tables[t, 1, i], 0.0, i
    w = x - i
    c0 = cold_weight * tables[t, 0, i] + (1.0 - cold_weight) * tables[t, 1, i]
    c1 = cold_weight * tables[t, 0, i + 1] + (1.0 - cold_weight) * tables[t, 1, i + 1]
    return (1.0 - w) * c0 + w * c1, (c1 - c0) * sx, i


@njit(inline="always")
def mu_and_slope_p(x, z, wac, wah, wbc, wbh, tables, ta, tb, z_min, sx):
    """`mu_and_slope` of the blend of tables ta and tb of the stack, mu = wac cold_a + wah hot_a +
    wbc cold_b + wbh hot_b (the cold weight and the pressure blend folded into four weights)."""
    n = tables.shape[2]
    i = cell_of(x, n)
    if i < 0:
        mu0 = wac * tables[ta, 0, 0] + wah * tables[ta, 1, 0] + wbc * tables[tb, 0, 0] + wbh * tables[tb, 1, 0]
        m = mu0 * math.exp(z - z_min)
        return m, m, i
    if i == n - 1:
        return (wac * tables[ta, 0, i] + wah * tables[ta, 1, i] + wbc * tables[tb, 0, i] + wbh * tables[tb, 1, i],
                0.0, i)
    w = x - i
    c0 = wac * tables[ta, 0, i] + wah * tables[ta, 1, i] + wbc * tables[tb, 0, i] + wbh * tables[tb, 1, i]
    c1 = (wac * tables[ta, 0, i + 1] + wah * tables[ta, 1, i + 1] + wbc * tables[tb, 0, i + 1]
          + wbh * tables[tb, 1, i + 1])
    return (1.0 - w) * c0 + w * c1, (c1 - c0) * sx, i


_LN10 = math.log(10.0)
_INV_LN10 = 1.0 / _LN10


@njit(inline="always")
def _exp_near_zero(d):
    """e^d for |d| below a table cell (ln 10 dlog10v ~ 0.03): four terms of its series."""
    return 1.0 + d * (1.0 + d * (0.5 + d * (1.0 / 6.0)))


# Residual tolerance of the implicit friction solve, relative to the trial
# speed: the friction force comes out to ~1e-5, far below the tables' accuracy.
SLIDING_TOL = 1e-5


@njit(inline="always")
def _first_iterate(guess, w_trial, v_min, lo):
    """(z, nu, hi) the solve starts from: the guess where it lies inside the
    bracket (whose top ln w_trial is then left for a bisection to take, inf),
    else the bracket's middle."""
    if v_min < guess < w_trial:
        return math.log(guess), guess, math.inf
    hi = math.log(w_trial)
    z = 0.5 * (lo + hi)
    return z, math.exp(z), hi


@njit(inline="always")
def _next_iterate(z, nu, f, df, lo, hi, w_trial, cell):
    """(z_new, nu_new, |dz|, newton, hi): the Newton step from z (residual f,
    slope df) if it stays inside the bracket and below w_trial, else the
    bisection (taking ln w_trial for the top if not yet known)."""
    newton = df > 0.0 and lo < z - f / df < hi
    if newton:
        z_new = z - f / df
        dz = abs(z_new - z)
        # Within a cell, e^dz by its series (relative error < 3e-8, far below SLIDING_TOL).
        nu_new = nu * _exp_near_zero(z_new - z) if dz < cell else math.exp(z_new)
        if nu_new < w_trial:
            return z_new, nu_new, dz, True, hi
    if hi == math.inf:
        hi = math.log(w_trial)
    z_new = 0.5 * (lo + hi)
    return z_new, math.exp(z_new), abs(z_new - z), False, hi


@njit(inline="always")
def _step_accepted(newton, dz, cell, nu, c, kink, tol):
    """Whether a Newton step dz into the next cell may be taken without evaluating:
    its residual's bound nu e^|dz| dz^2 / 2 (the curvature of nu = e^z) plus
    c kink |dz| (mu's change of slope at the cell's end) is below tol."""
    return newton and dz < cell and dz * (0.5 * nu * (1.0 + dz * (1.0 + dz)) * dz + c * kink) < tol  # e^dz <= 1 + dz + dz^2


@njit(inline="always")
def sliding_speed(w_trial, c, cold_weight, tables, t, lv0, dlv, kinks, guess):
    """Solve nu + c mu(nu) = w_trial for the implicit sliding speed nu >= 0,
    mu being table t of the stack `tables` (n, 2, n_v), kinks[t] its kinks.

    The table is indexed in place rather than passed as a slice: a slice is a
    new array, whose reference count costs two atomic operations in a caller
    that counts references (see `_jit`).
    w_trial is the speed the element would have without friction this step
    and c = N * compliance / dt converts friction coefficient to speed.  The
    root lies in (0, w_trial].  Below the table (sticking) mu is linear in
    nu and the root is explicit; otherwise safeguarded Newton in z = ln nu
    from `guess` (the previous step's nu) inside a bisection bracket, since
    the velocity-weakening hot branch may make the equation non-monotone.
    The residual must fall below SLIDING_TOL * w_trial.  mu is linear in z
    within a table cell, so a Newton step that stays in its cell has its
    residual from the cell's line, without a lookup.  One into the next cell
    whose bound on the residual (`_step_accepted`, with `FrictionLaw.kink`)
    is below that is taken without evaluating again.  The bracket's upper
    end ln w_trial is taken only if a bisection needs it; until then a
    Newton step whose nu passes w_trial is refused.  Returns -1.0 if the
    inputs are not finite.
    """
    if not (math.isfinite(w_trial) and math.isfinite(c)):
        return -1.0
    if w_trial <= 0.0:
        return 0.0
    if c <= 0.0:
        return w_trial
    z_min = lv0 * _LN10
    v_min = math.exp(z_min)
    mu_min = cold_weight * tables[t, 0, 0] + (1.0 - cold_weight) * tables[t, 1, 0]
    if v_min >= w_trial or v_min + c * mu_min >= w_trial:
        return w_trial / (1.0 + c * mu_min / v_min)
    lo = z_min
    z, nu, hi = _first_iterate(guess, w_trial, v_min, lo)
    tol = SLIDING_TOL * w_trial
    cell = dlv * _LN10
    n = tables.shape[2]
    sx, x0 = _INV_LN10 / dlv, lv0 / dlv  # loop invariants: no division stays in the loop
    mu, dmu, i = mu_and_slope(z * sx - x0, z, cold_weight, tables, t, z_min, sx)
    for _ in range(50):
        f = nu + c * mu - w_trial
        if abs(f) <= tol:
            return nu
        if f > 0.0:
            hi = z
        else:
            lo = z
        z_new, nu_new, dz, newton, hi = _next_iterate(z, nu, f, nu + c * dmu, lo, hi, w_trial, cell)
        if dz < 1e-12 or hi - lo < 1e-12:
            return nu_new
        x_new = z_new * sx - x0
        if newton and i >= 0 and cell_of(x_new, n) == i:
            mu += dmu * (z_new - z)
        else:
            if _step_accepted(newton, dz, cell, nu, c, kinks[t, min(max(i, 0), n - 2)], tol):
                return nu_new
            mu, dmu, i = mu_and_slope(x_new, z_new, cold_weight, tables, t, z_min, sx)
        z, nu = z_new, nu_new
    return nu


@njit(inline="always")
def sliding_speed_p(w_trial, c, cold_weight, tables, ta, tb, wp, lv0, dlv, kinks, guess):
    """`sliding_speed` against the blend (1 - wp) ta + wp tb of tables ta and tb
    of the stack (a column's pressure between two of the law's); the
    blend's kink is at most (1 - wp) kinks[ta] + wp kinks[tb].  The kernels call
    `sliding_speed` itself for a law independent of pressure: the blend
    costs a second table's reads, and one routine branching on wp inside
    its Newton loop measured 30 % slower per solve on that path.
    """
    if not (math.isfinite(w_trial) and math.isfinite(c)):
        return -1.0
    if w_trial <= 0.0:
        return 0.0
    if c <= 0.0:
        return w_trial
    z_min = lv0 * _LN10
    v_min = math.exp(z_min)
    wac, wah = cold_weight * (1.0 - wp), (1.0 - cold_weight) * (1.0 - wp)
    wbc, wbh = cold_weight * wp, (1.0 - cold_weight) * wp
    mu_min = wac * tables[ta, 0, 0] + wah * tables[ta, 1, 0] + wbc * tables[tb, 0, 0] + wbh * tables[tb, 1, 0]
    if v_min >= w_trial or v_min + c * mu_min >= w_trial:
        return w_trial / (1.0 + c * mu_min / v_min)
    lo = z_min
    z, nu, hi = _first_iterate(guess, w_trial, v_min, lo)
    tol = SLIDING_TOL * w_trial
    cell = dlv * _LN10
    n = tables.shape[2]
    sx, x0 = _INV_LN10 / dlv, lv0 / dlv
    mu, dmu, i = mu_and_slope_p(z * sx - x0, z, wac, wah, wbc, wbh, tables, ta, tb, z_min, sx)
    for _ in range(50):
        f = nu + c * mu - w_trial
        if abs(f) <= tol:
            return nu
        if f > 0.0:
            hi = z
        else:
            lo = z
        z_new, nu_new, dz, newton, hi = _next_iterate(z, nu, f, nu + c * dmu, lo, hi, w_trial, cell)
        if dz < 1e-12 or hi - lo < 1e-12:
            return nu_new
        x_new = z_new * sx - x0
        if newton and i >= 0 and cell_of(x_new, n) == i:
            mu += dmu * (z_new - z)
        else:
            k = min(max(i, 0), n - 2)
            if _step_accepted(newton, dz, cell, nu, c, (1.0 - wp) * kinks[ta, k] + wp * kinks[tb, k], tol):
                return nu_new
            mu, dmu, i = mu_and_slope_p(x_new, z_new, wac, wah, wbc, wbh, tables, ta, tb, z_min, sx)
        z, nu = z_new, nu_new
    return nu


@njit(inline="always")
def column_sliding_speed(w_trial, c, cold_weight, tables, ta, tb, wp, n_p, lv0, dlv, kinks, guess):
    """The kernels' solve of one column: `sliding_speed` on table ta for a law
    independent of pressure (n_p = 1), else `sliding_speed_p` on the blend of ta and tb."""
    if n_p == 1:
        return sliding_speed(w_trial, c, cold_weight, tables, ta, lv0, dlv, kinks, guess)
    return sliding_speed_p(w_trial, c, cold_weight, tables, ta, tb, wp, lv0, dlv, kinks, guess)
