"""`mjtire plot DIR [DIR ...] [--out DIR]`: PNG figures in the paper's manner.

What is drawn depends on what each result directory holds:

- ``curve.csv`` (a sweep): ``mu_slip.png`` (mu_x against slip),
  ``mu_theta.png`` (mu_y against slip angle) and ``mz.png`` (M_z against
  slip and/or slip angle), each overlaying every sweep given (legend: the
  scenario's name from summary.json, else the directory's name, with its
  speed, load and footprint pressure; one line per value of the other slip
  variable when it takes several).  A sweep whose M_z is zero to round-off
  (pure braking) gets no ``mz.png`` (`mjtire plot` prints "skipped ...").
- ``curve.csv`` with ``camber_deg`` or ``turn_slip_per_m`` varying:
  ``camber.png`` / ``turn_slip.png``, F_y / F_z and M_z against camber or
  turn slip, one line per slip angle (these sweeps stay off the plots above);
- ``curve.csv`` with several loads and the slip varying: ``mu_max_load.png``,
  each curve's mu_max against its load (the footprint-size study);
- ``parking.csv`` (`mjtire.parking`): ``parking_<label>.png``, the bore
  torque against the steer angle with the rigid sliding footprint's value;
- ``timeseries.csv`` of a car run: ``car_<label>.png``, its path, yaw rate
  and lateral acceleration, steer against lateral acceleration, each
  wheel's slip and load, and the g-g diagram;
- ``timeseries.csv`` (a vehicle run): ``abs_<label>.png``, the ABS traces
  v_c and v_R, slip and brake torque against time, and
  ``mu_path_<label>.png``, the dynamic path mu_eff(t) against slip(t) over
  the steady mu_x-slip curves of the sweeps given alongside.
- ``snapshot_<i>.npz`` (arrays x0, y0, ux, uy of shape (Nx, Ny), as from
  `Tire.block_positions()` / `Tire.body_displacement()`; optionally the
  tread columns x_m, y_m, stress_x_Pa, stress_y_Pa): ``lattice_<label>_<i>.png``,
  undeformed (grey) and deformed (blue) body blocks, deformed = undeformed +
  magnification * displacement, around the footprint (its length on either
  side, at least 30 % of the circumference; the npz's ``magnification`` if it has one,
  else the 1-2-5 value that shows the largest displacement as about 0.4 of
  the smaller block spacing; the title says which), and the footprint's
  friction stress magnitude when the tread columns are there.
- ``block_history.csv`` (t_s, x_m, stress_x_Pa, stress_y_Pa, ...):
  ``block_<label>.png``, one tread block's stress against time.
- a transient heat run's ``timeseries.csv`` (mjtire.transient; `mjtire.plot_heat`):
  ``hysteresis.png``, mu_x against slip up and down of every run whose slip
  rises and falls, and ``heat_<label>.png``, its temperatures and friction
  against time.

Figures are `FIGSIZE_IN` at `DPI` (ABS traces `ABS_FIGSIZE_IN`), written
atomically (temporary file, then os.replace) with matplotlib's Agg canvas
(no pyplot, no display).  Exit status 2 with one line when matplotlib is
missing, a DIR does not exist, or a DIR holds nothing to plot.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FIGSIZE_IN = (6.4, 4.8)
ABS_FIGSIZE_IN = (6.4, 7.2)
DPI = 150


def figure_pixels(name: str) -> tuple[int, int]:
    """(width, height) in pixels of a figure written under `name`."""
    w, h = ABS_FIGSIZE_IN if name.startswith("abs_") else FIGSIZE_IN
    return round(w * DPI), round(h * DPI)


@dataclass
class ResultDir:
    path: Path
    label: str
    curve: dict[str, np.ndarray] | None = None
    timeseries: dict[str, np.ndarray] | None = None
    snapshots: list[Path] = field(default_factory=list)
    block_history: dict[str, np.ndarray] | None = None
    parking: dict[str, np.ndarray] | None = None
    pressure_Pa: float | None = None  # the footprint's nominal pressure, from summary.json

    @property
    def empty(self) -> bool:
        return (self.curve is None and self.timeseries is None and not self.snapshots and self.block_history is None
                and self.parking is None)


def read_csv_columns(path: Path) -> dict[str, np.ndarray] | None:
    """Numeric columns of a CSV file by header name; None when it has no data rows."""
    import io

    from .io import read_text_file

    rows = list(csv.DictReader(io.StringIO(read_text_file(path, path.name), newline="")))
    if not rows:
        return None
    out = {}
    for k in rows[0]:
        try:
            out[k] = np.array([float(r[k]) for r in rows])
        except (TypeError, ValueError):
            continue
    return out


def _label(path: Path) -> str:
    """The scenario's name from summary.json (``name``, or ``scenario`` as a name,
    a path or a table with a name), else the directory's name."""
    try:
        summary = json.loads((path / "summary.json").read_text())
    except (OSError, ValueError):
        summary = None
    if isinstance(summary, dict):
        sc = summary.get("scenario")
        for cand in (summary.get("name"), sc.get("name") if isinstance(sc, dict) else sc):
            if isinstance(cand, str) and cand.strip():
                cand = cand.strip()
                return Path(cand).stem if cand.endswith(".toml") else cand
    return path.resolve().name


def _pressure(path: Path) -> float | None:
    """The footprint pressure of a sweep's summary.json (tire_params, else the scenario's), Pa."""
    try:
        s = json.loads((path / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(s, dict):
        return None
    tables = [t.get("footprint") for t in (s.get("tire_params"), s.get("scenario")) if isinstance(t, dict)]
    for table in tables:
        if isinstance(table, dict) and isinstance(table.get("pressure_Pa"), (int, float)):
            return float(table["pressure_Pa"])
    return None


def conditions(d: ResultDir) -> str:
    """'27 m/s, 2.0 kN, 0.10 MPa': a sweep's speed and load (when one value each) and footprint
    pressure, for legends ("" for what the directory does not say)."""
    c, parts = d.curve or {}, []
    for key, fmt in (("speed_mps", lambda v: f"{v:g} m/s"), ("load_N", lambda v: f"{v / 1e3:.1f} kN")):
        if key in c and len(c[key]) and np.ptp(c[key]) == 0:
            parts.append(fmt(float(c[key][0])))
    if d.pressure_Pa is not None:
        parts.append(f"{d.pressure_Pa / 1e6:.2f} MPa")
    return ", ".join(parts)


def load_dir(path: Path) -> ResultDir:
    d = ResultDir(path, _label(path), pressure_Pa=_pressure(path))
    if (path / "curve.csv").is_file():
        d.curve = read_csv_columns(path / "curve.csv")
    if (path / "timeseries.csv").is_file():
        d.timeseries = read_csv_columns(path / "timeseries.csv")
    d.snapshots = sorted(path.glob("snapshot_*.npz"), key=_natural)
    if (path / "block_history.csv").is_file():
        d.block_history = read_csv_columns(path / "block_history.csv")
    if (path / "parking.csv").is_file():
        d.parking = read_csv_columns(path / "parking.csv")
    return d


def _natural(p: Path):
    return [int(s) if s.isdigit() else s for s in re.split(r"(\d+)", p.stem)]


def _slug(s: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", s).strip("_") or "run"


# -- drawing -----------------------------------------------------------------------
class _Writer:
    def __init__(self, out: Path):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self._Figure, self._Canvas = Figure, FigureCanvasAgg
        self.out = out
        self.written: list[Path] = []
        self.skipped: list[str] = []  # figures or panels left out, and why

    def figure(self, name: str, nrows: int = 1, ncols: int = 1, **kw):
        size = ABS_FIGSIZE_IN if name.startswith("abs_") else FIGSIZE_IN
        fig = self._Figure(figsize=size, dpi=DPI, layout="constrained")
        self._Canvas(fig)
        axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
        return fig, axes

    def save(self, fig, name: str) -> Path:
        target = self.out / name
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=self.out)
        try:
            with os.fdopen(fd, "wb") as f:
                fig.savefig(f, format="png", dpi=DPI)
            os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        self.written.append(target)
        return target


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _groups(c: dict[str, np.ndarray], x: str, other: str):
    """(label suffix, mask) per value of `other` (one group if it does not vary)."""
    g = c.get(other, np.zeros_like(c[x]))
    values = list(dict.fromkeys(np.round(g, 12).tolist()))
    if len(values) == 1:
        return [("", np.ones(len(g), bool))]
    unit = " deg" if other == "slip_angle_deg" else ""
    name = "theta" if other == "slip_angle_deg" else "s"
    return [(f", {name} = {v:g}{unit}", np.isclose(g, v)) for v in values]


def _varies(c: dict | None, key: str) -> bool:
    return c is not None and key in c and len(c[key]) > 1 and np.ptp(c[key]) > 0


def _curve_lines(ax, sweeps, x, y, other, scale=1.0, **kw):
    for d in sweeps:
        c = d.curve
        cond = conditions(d)
        for suffix, m in _groups(c, x, other):
            order = np.argsort(c[x][m], kind="stable")
            label = d.label + (f" ({cond})" if cond else "") + suffix
            ax.plot(c[x][m][order], scale * c[y][m][order], marker="o", ms=3, label=label, **kw)


def mz_is_roundoff(c: dict[str, np.ndarray]) -> bool:
    """M_z zero to round-off (pure braking): |M_z| <= 1e-9 N m per newton of load times 1 m."""
    from .recording_images import is_roundoff

    return is_roundoff(c["Mz_Nm"], float(np.max(np.abs(c.get("Fz_N", c.get("load_N", np.ones(1)))))))


def plot_mu_slip(w: _Writer, sweeps) -> None:
    fig, ((ax,),) = w.figure("mu_slip.png")
    _curve_lines(ax, sweeps, "slip", "mu_x", "slip_angle_deg")
    ax.set(xlabel="slip s", ylabel=r"friction coefficient $\mu_x$", title=r"$\mu$-slip (braking)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    w.save(fig, "mu_slip.png")


def plot_mu_theta(w: _Writer, sweeps) -> None:
    fig, ((ax,),) = w.figure("mu_theta.png")
    _curve_lines(ax, sweeps, "slip_angle_deg", "mu_y", "slip")
    ax.set(xlabel=r"slip angle $\theta$ (deg)", ylabel=r"friction coefficient $\mu_y$",
           title=r"$\mu$-$\theta$ (cornering)")
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    w.save(fig, "mu_theta.png")


def plot_mz(w: _Writer, by_slip, by_angle) -> None:
    panels = [(d, "slip", "slip_angle_deg", "slip s") for d in [by_slip] if d] + \
             [(d, "slip_angle_deg", "slip", r"slip angle $\theta$ (deg)") for d in [by_angle] if d]
    fig, axes = w.figure("mz.png", 1, len(panels))
    for ax, (sweeps, x, other, xlabel) in zip(axes[0], panels):
        _curve_lines(ax, sweeps, x, "Mz_Nm", other)
        ax.axhline(0, color="k", lw=0.5)
        ax.set(xlabel=xlabel, ylabel=r"self-aligning moment $M_z$ (N m)")
        ax.grid(alpha=0.3)
        # Below the panel: two panels side by side leave no room inside for labels this long.
        ax.legend(fontsize="x-small", loc="upper center", bbox_to_anchor=(0.5, -0.14))
    fig.suptitle("self-aligning moment")
    w.save(fig, "mz.png")


def _spun(c: dict) -> bool:
    """A camber or turn-slip sweep."""
    return _varies(c, "camber_deg") or _varies(c, "turn_slip_per_m")


def plot_spin_sweep(w: _Writer, sweeps, x: str, name: str, xlabel: str, title: str) -> None:
    """F_y / F_z and M_z against camber or turn slip, one line per slip angle."""
    fig, axes = w.figure(name, 1, 2)
    for d in sweeps:
        c = d.curve
        for suffix, m in _groups(c, x, "slip_angle_deg"):
            order = np.argsort(c[x][m], kind="stable")
            fz = np.maximum(c["Fz_N"][m][order], 1e-9)
            axes[0, 0].plot(c[x][m][order], c["Fy_N"][m][order] / fz, marker="o", ms=3, label=d.label + suffix)
            axes[0, 1].plot(c[x][m][order], c["Mz_Nm"][m][order], marker="o", ms=3, label=d.label + suffix)
    axes[0, 0].set(xlabel=xlabel, ylabel=r"$F_y / F_z$ (on the rim, > 0 to the left)")
    axes[0, 1].set(xlabel=xlabel, ylabel=r"$M_z$ (N m)")
    for ax in axes[0]:
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize="x-small")
    fig.suptitle(title)
    w.save(fig, name)


def plot_mu_max_load(w: _Writer, sweeps) -> None:
    """Each (load) curve's mu_max against its load, one line per sweep."""
    fig, ((ax,),) = w.figure("mu_max_load.png")
    for d in sweeps:
        c = d.curve
        loads = sorted(set(np.round(c["load_N"], 9).tolist()))
        mu = [float(np.max(c["mu_x"][np.isclose(c["load_N"], L)])) for L in loads]
        ax.plot(np.array(loads) / 1e3, mu, marker="o", ms=4, label=d.label)
    ax.set(xlabel="load $F_N$ (kN)", ylabel=r"$\mu_{max}$ (braking)", title=r"$\mu_{max}$ against load")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    w.save(fig, "mu_max_load.png")


def plot_parking(w: _Writer, d: ResultDir) -> None:
    p = d.parking
    name = f"parking_{_slug(d.label)}.png"
    fig, ((ax,),) = w.figure(name)
    ax.plot(p["steer_deg"], p["bore_Nm"], label="lattice")
    try:
        rigid = json.loads((d.path / "summary.json").read_text()).get("rigid_bore_torque_Nm")
    except (OSError, ValueError):
        rigid = None
    if isinstance(rigid, (int, float)):
        ax.axhline(rigid, color="k", ls="--", lw=1, label=f"rigid footprint sliding (hot): {rigid:.0f} N m")
    ax.set(xlabel="steer angle at standstill (deg)", ylabel="bore torque $-M_z$ (N m)",
           title=f"parking moment: {d.label}")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    w.save(fig, name)


def plot_abs(w: _Writer, d: ResultDir) -> None:
    ts = d.timeseries
    name = f"abs_{_slug(d.label)}.png"
    fig, axes = w.figure(name, 3, 1, sharex=True)
    a0, a1, a2 = axes[:, 0]
    t = ts["t_s"]
    if "v_c_mps" in ts:
        a0.plot(t, ts["v_c_mps"], label=r"$v_c$ (car)")
    if "v_R_mps" in ts:
        a0.plot(t, ts["v_R_mps"], label=r"$v_R$ (rolling)", lw=0.8)
    a0.set(ylabel="velocity (m/s)", title=f"ABS braking: {d.label}")
    a0.legend(fontsize="small")
    if "slip" in ts:
        a1.plot(t, ts["slip"], color="C2")
    a1.set(ylabel="slip s")
    if "brake_torque_Nm" in ts:
        a2.plot(t, ts["brake_torque_Nm"], color="C3", drawstyle="steps-post")
    a2.set(xlabel="time t (s)", ylabel=r"brake torque $M_B$ (N m)")
    for a in (a0, a1, a2):
        a.grid(alpha=0.3)
    w.save(fig, name)


WHEELS = ("fl", "fr", "rl", "rr")


def is_car_run(ts: dict[str, np.ndarray]) -> bool:
    return "x_m" in ts and "fl_slip" in ts


def plot_car(w: _Writer, d: ResultDir) -> None:
    """A car run (mjtire.maneuvers): path, yaw rate and lateral acceleration,
    steer against lateral acceleration, each wheel's slip and load, g-g."""
    from matplotlib.ticker import MaxNLocator

    ts = d.timeseries
    name = f"car_{_slug(d.label)}.png"
    fig, axes = w.figure(name, 3, 2)
    t = ts["t_s"]
    a = axes[0, 0]
    a.plot(ts["x_m"], ts["y_m"], color="C0")
    v0 = f", from {ts['v_mps'][0]:.1f} m/s" if "v_mps" in ts and len(t) else ""
    a.set(xlabel="x (m)", ylabel="y (m)", title=f"path: {d.label}{v0}", aspect="equal", adjustable="datalim")
    a = axes[0, 1]
    r_max, ay_max = float(np.max(np.abs(ts["yaw_rate_radps"]))), float(np.max(np.abs(ts["ay_mps2"])))
    if r_max < 1e-9 and ay_max < 1e-6:  # straight and symmetric: round-off, not a signal
        a.text(0.5, 0.5, f"no yaw, no lateral acceleration\n(round-off: max |r| {r_max:.0e} rad/s)", ha="center",
               va="center", transform=a.transAxes, fontsize="small")
        a.set_xticks([])
        a.set_yticks([])
        w.skipped.append(f"{name}: yaw rate and a_y (zero to round-off)")
    else:
        a.plot(t, ts["yaw_rate_radps"], color="C0", label="yaw rate (rad/s)")
        a.plot(t, ts["ay_mps2"] / 9.81, color="C1", label=r"$a_y$ (g)")
        a.legend(fontsize="x-small", loc="upper left")
    a.set(xlabel="time t (s)", ylabel="rad/s; g", title=r"yaw rate and $a_y$")
    a = axes[1, 0]
    if np.max(np.abs(ts["steer_deg"])) == 0.0:  # not steered: say so instead of plotting a line at 0
        a.text(0.5, 0.5, "no steering in this run\n(road-wheel steer 0 throughout)", ha="center", va="center",
               transform=a.transAxes, fontsize="small")
        a.set_xticks([])
        a.set_yticks([])
        w.skipped.append(f"{name}: steer against a_y (the steer is 0 throughout)")
    else:
        a.plot(ts["ay_mps2"] / 9.81, ts["steer_deg"], ".", ms=2, color="C2")
        a.xaxis.set_major_locator(MaxNLocator(4))
    a.set(xlabel=r"lateral acceleration $a_y$ (g)", ylabel="road-wheel steer (deg)", title="steer against $a_y$")
    a = axes[1, 1]
    moving = ts["v_mps"] > 1.0  # the slip ratio means nothing near standstill
    for k, wname in enumerate(WHEELS):
        a.plot(t, np.where(moving, ts[f"{wname}_slip"], np.nan), color=f"C{k}", lw=0.8, label=wname)
    a.set(xlabel="time t (s)", ylabel="slip s", title="slip per wheel (above 1 m/s)", ylim=(-0.1, 1.05))
    a.legend(fontsize="x-small", ncols=4, loc="upper left")
    a = axes[2, 0]
    for k, wname in enumerate(WHEELS):
        a.plot(t, ts[f"{wname}_Fz_N"] / 1e3, color=f"C{k}", lw=0.8, label=wname)
    a.set(xlabel="time t (s)", ylabel=r"load $F_z$ (kN)", title="load per wheel")
    a.set_ylim(0.0, 1.25 * max(float(np.nanmax(ts[f"{wname}_Fz_N"])) for wname in WHEELS) / 1e3)
    a.legend(fontsize="x-small", ncols=4, loc="upper left")
    a = axes[2, 1]
    a.plot(ts["ay_mps2"] / 9.81, ts["ax_mps2"] / 9.81, color="C4", lw=0.8)
    a.set(xlabel=r"$a_y$ (g)", ylabel=r"$a_x$ (g)", title="g-g diagram", aspect="equal", adjustable="datalim")
    for a in axes.ravel():
        a.grid(alpha=0.3)
    w.save(fig, name)


def plot_mu_path(w: _Writer, d: ResultDir, sweeps) -> None:
    ts = d.timeseries
    if "slip" not in ts or "mu_eff" not in ts:
        return
    name = f"mu_path_{_slug(d.label)}.png"
    fig, ((ax,),) = w.figure(name)
    styles = ("--", ":", "-.", (0, (5, 1, 1, 1)))
    for i, s in enumerate(sweeps):
        c = s.curve
        if not _varies(c, "slip"):
            continue
        g = c.get("slip_angle_deg", np.zeros_like(c["slip"]))
        m = np.isclose(g, g[np.argmin(np.abs(g))])  # the curve nearest straight braking
        order = np.argsort(c["slip"][m], kind="stable")
        ax.plot(c["slip"][m][order], c["mu_x"][m][order], ls=styles[i % len(styles)], color=str(0.55 * (i % 3) / 2),
                lw=1.3, label=f"steady: {s.label}" + (f" ({conditions(s)})" if conditions(s) else ""))
    ax.plot(ts["slip"], ts["mu_eff"], color="C0", lw=0.8, alpha=0.8, label=f"dynamic: {d.label}")
    ax.plot(ts["slip"][:1], ts["mu_eff"][:1], "o", color="C2", ms=4, label="start")
    ax.set(xlabel="slip s", ylabel=r"$\mu_\mathrm{eff}(t) = F_x/F_N$", title=r"dynamic $\mu$-slip path")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    w.save(fig, name)


def _nice_magnification(u_max: float, spacing: float) -> float:
    if not (u_max > 0 and spacing > 0):
        return 1.0
    raw = 0.4 * spacing / u_max
    if raw <= 1:
        return 1.0
    e = 10 ** math.floor(math.log10(raw))
    return max(m * e for m in (1, 2, 5) if m * e <= raw)


def plot_snapshot(w: _Writer, d: ResultDir, path: Path) -> None:
    with np.load(path) as z:
        arr = {k: z[k] for k in z.files}
    x0, y0, ux, uy = (np.asarray(arr[k], float) for k in ("x0", "y0", "ux", "uy"))
    u = np.hypot(ux, uy)
    u_max = float(u.max()) if u.size else 0.0
    dx = float(np.median(np.abs(np.diff(np.sort(np.unique(np.round(x0, 9))))))) if x0.size > 1 else 0.0
    ys = np.unique(np.round(y0, 9))
    dy = float(np.median(np.diff(ys))) if len(ys) > 1 else dx
    mag = float(arr["magnification"]) if "magnification" in arr else _nice_magnification(u_max, min(dx, dy) or dx)
    # Window around the footprint: 3 footprint lengths (from the tread columns in
    # contact), at least 30 % of the circumference, centred on x = 0.
    has_tread = all(k in arr for k in ("x_m", "y_m", "stress_x_Pa", "stress_y_Pa")) and np.size(arr["x_m"]) > 0
    if has_tread:
        lo, hi = float(np.min(arr["x_m"])), float(np.max(arr["x_m"]))
    else:
        lo = hi = 0.0
    margin = max(hi - lo, 0.15 * float(np.ptp(x0)), 5 * dx)
    lo, hi = lo - margin, hi + margin
    name = f"lattice_{_slug(d.label)}_{_slug(path.stem.removeprefix('snapshot_'))}.png"
    fig, axes = w.figure(name, 2 if has_tread else 1, 1, sharex=True)
    ax = axes[0, 0]
    m = (x0 >= lo) & (x0 <= hi)
    ax.plot(x0[m] * 1e3, y0[m] * 1e3, "o", mfc="none", mec="0.5", ms=5, mew=0.8, label="undeformed")
    ax.plot((x0 + mag * ux)[m] * 1e3, (y0 + mag * uy)[m] * 1e3, "o", color="C0", ms=2.5,
            label=f"deformed (displacement x {mag:g})")
    what = []
    for k, fmt in (("slip", "s = {:g}"), ("slip_angle_deg", "theta = {:g} deg"), ("t_s", "t = {:.3f} s")):
        if k in arr:
            what.append(fmt.format(float(arr[k])))
    ax.set(ylabel="y (mm)", title=f"body blocks, max |u| = {u_max * 1e3:.2f} mm" + (f"  ({', '.join(what)})" if what else ""))
    fig.legend(fontsize="small", loc="outside lower center", ncols=2)
    if has_tread:
        a2 = axes[1, 0]
        sig = np.hypot(arr["stress_x_Pa"], arr["stress_y_Pa"]) / 1e6
        sc = a2.scatter(np.asarray(arr["x_m"]) * 1e3, np.asarray(arr["y_m"]) * 1e3, c=sig, s=6, cmap="viridis",
                        vmin=0)
        fig.colorbar(sc, ax=a2, label=r"$|\sigma|$ (MPa)")
        a2.set(ylabel="y (mm)", title="footprint: friction stress on the tread blocks")
        a2.set_xlabel("x along the heading (mm)")
    else:
        ax.set_xlabel("x along the heading (mm)")
    w.save(fig, name)


def plot_block_history(w: _Writer, d: ResultDir) -> None:
    b = d.block_history
    t = b.get("t_s", np.arange(len(next(iter(b.values())))))
    name = f"block_{_slug(d.label)}.png"
    fig, ((ax,),) = w.figure(name)
    for k, lab in (("stress_x_Pa", r"$\sigma_x$"), ("stress_y_Pa", r"$\sigma_y$")):
        if k in b:
            ax.plot(t * 1e3, b[k] / 1e6, label=lab)
    if "in_contact" in b and np.any(b["in_contact"] > 0):
        tc = t[b["in_contact"] > 0]
        ax.axvspan(tc.min() * 1e3, tc.max() * 1e3, color="0.9", zorder=0, label="in contact")
    ax.set(xlabel="time (ms)", ylabel="stress (MPa)", title=f"one tread block through the footprint: {d.label}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    w.save(fig, name)


# -- the verb ----------------------------------------------------------------------
def make_figures(dirs: list[ResultDir], out: Path, notes: list[str] | None = None) -> list[Path]:
    """Write every figure the directories allow into out; returns the paths.  `notes`, when
    given, receives a line per figure or panel left out (a quantity zero to round-off)."""
    out.mkdir(parents=True, exist_ok=True)
    w = _Writer(out)
    _unique_labels(dirs)
    spun = [d for d in dirs if d.curve is not None and _spun(d.curve)]
    sweeps = [d for d in dirs if d.curve is not None and not _spun(d.curve)]
    by_slip = [d for d in sweeps if _varies(d.curve, "slip") and "mu_x" in d.curve]
    by_angle = [d for d in sweeps if _varies(d.curve, "slip_angle_deg") and "mu_y" in d.curve]
    cambers = [d for d in spun if _varies(d.curve, "camber_deg")]
    turns = [d for d in spun if _varies(d.curve, "turn_slip_per_m")]
    if cambers:
        plot_spin_sweep(w, cambers, "camber_deg", "camber.png", "camber (deg, > 0 leaning left)",
                        "camber thrust and camber moment")
    if turns:
        plot_spin_sweep(w, turns, "turn_slip_per_m", "turn_slip.png", r"turn slip $\dot\psi / v_c$ (1/m)",
                        "turn slip")
    by_load = [d for d in by_slip if _varies(d.curve, "load_N")]
    if by_load:
        plot_mu_max_load(w, by_load)
    if by_slip:
        plot_mu_slip(w, by_slip)
    if by_angle:
        plot_mu_theta(w, by_angle)
    # A quantity that is zero to round-off gets no figure (its noise would be drawn as a signal).
    noise = [d for d in sweeps if "Mz_Nm" in d.curve and mz_is_roundoff(d.curve)]
    w.skipped += [f"mz.png: M_z is zero to round-off in {d.label} (max |M_z| "
                  f"{float(np.max(np.abs(d.curve['Mz_Nm']))):.1e} N m)" for d in noise]
    mz_slip = [d for d in by_slip if "Mz_Nm" in d.curve and d not in noise]
    mz_angle = [d for d in by_angle if "Mz_Nm" in d.curve and d not in noise]
    if mz_slip or mz_angle:
        plot_mz(w, mz_slip, mz_angle)
    from .plot_heat import is_loop, is_transient_run, plot_heat_traces, plot_hysteresis

    transient = [d for d in dirs if is_transient_run(d.timeseries)]
    loops = [d for d in transient if is_loop(d.timeseries)]
    if loops:
        plot_hysteresis(w, loops)
    for d in transient:
        plot_heat_traces(w, d, _slug(d.label))
    for d in dirs:
        if d in transient:
            pass
        elif d.timeseries is not None and is_car_run(d.timeseries):
            plot_car(w, d)
        elif d.timeseries is not None and "t_s" in d.timeseries:
            plot_abs(w, d)
            plot_mu_path(w, d, by_slip)
        for p in d.snapshots:
            plot_snapshot(w, d, p)
        if d.block_history is not None:
            plot_block_history(w, d)
        if d.parking is not None:
            plot_parking(w, d)
    if notes is not None:
        notes.extend(w.skipped)
    return w.written


def _unique_labels(dirs: list[ResultDir]) -> None:
    seen: dict[str, int] = {}
    for d in dirs:
        seen[d.label] = seen.get(d.label, 0) + 1
    for d in dirs:
        if seen[d.label] > 1:
            d.label = f"{d.label} ({d.path.name})" if d.path.name != d.label else str(d.path)


def plot_main(args) -> int:
    """The `mjtire plot` verb (args.dirs, args.out); returns the exit status."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("error: mjtire plot needs matplotlib (pip install 'mjtire[plot]')", file=sys.stderr)
        return 2
    dirs = []
    for s in args.dirs:
        p = Path(s)
        if not p.is_dir():
            print(f"error: {s}: not a directory", file=sys.stderr)
            return 2
        try:
            d = load_dir(p)
        except (OSError, ValueError) as exc:
            print(f"error: {s}: cannot read ({exc})", file=sys.stderr)
            return 2
        if d.empty:
            print(f"error: {s}: nothing to plot (no curve.csv, timeseries.csv, snapshot_*.npz, "
                  f"block_history.csv or parking.csv with data)", file=sys.stderr)
            return 2
        dirs.append(d)
    out = Path(args.out) if getattr(args, "out", None) else Path(args.dirs[0])
    from .io import check_output_dir
    from .params import ParameterError

    try:
        check_output_dir(out, "--out")
    except ParameterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    notes: list[str] = []
    written = make_figures(dirs, out, notes)
    for n in notes:
        print(f"skipped {n}")
    if getattr(args, "tir", None):
        from .magic_formula import MagicFormula
        from .tir import TirError
        from .tir_plot import overlay_figure

        try:
            mf = MagicFormula.from_tir(args.tir)
            written.append(overlay_figure([d.path for d in dirs if d.curve is not None], mf,
                                          out / f"tir_{_slug(Path(args.tir).stem)}.png"))
        except (TirError, ValueError) as exc:
            print(f"error: --tir: {exc}", file=sys.stderr)
            return 2
    if not written:
        print("error: nothing to plot in the given directories", file=sys.stderr)
        return 2
    for p in written:
        print(p)
    return 0
