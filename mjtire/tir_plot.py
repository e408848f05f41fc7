"""A Magic Formula `.tir` drawn over mjtire sweep curves (`mjtire plot DIR ... --tir FILE.tir`).

`overlay_figure(dirs, mf, path)` writes one PNG of four panels: mu_x
against slip s (points with theta = 0), mu_y and M_z against slip angle
(points with s = 0), one colour per load; and the combined-slip points at
the load nearest FNOMIN, mu_x and mu_y against s, one colour per slip
angle.  Each series of mjtire points gets the MF curve at the same load
and slips as a line, in mjtire's signs (mu_x = -F_x / F_N with kappa = -s;
mu_y = -F_y / F_N).  Curves with a `camber_deg` column keep their cambered
points out of those panels; with any, a third row shows mu_y and M_z against
slip angle at the load nearest FNOMIN, one colour per camber (the MF at
gamma = -camber, `mjtire.magic_formula`).
Written atomically with matplotlib's Agg canvas.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .magic_formula import MagicFormula


def _curves(dirs) -> list[dict[str, np.ndarray]]:
    from .plot import read_csv_columns

    out = []
    for d in dirs:
        p = Path(d) / "curve.csv"
        if p.is_file():
            c = read_csv_columns(p)
            if c is not None:
                out.append(c)
    return out


def _split_camber(c: dict[str, np.ndarray]):
    """(the points at zero camber, the cambered points) of one curve, as column dicts."""
    g = c.get("camber_deg")
    if g is None:
        return c, None
    flat = np.isclose(g, 0.0)
    pick = lambda m: {k: v[m] for k, v in c.items()}  # noqa: E731
    return pick(flat), (pick(~flat) if np.any(~flat) else None)


def _series(c: dict[str, np.ndarray], x: str, other: str):
    """(load, other value, mask) for each load and value of the other slip."""
    for load in dict.fromkeys(np.round(c["load_N"], 6).tolist()):
        for o in dict.fromkeys(np.round(c[other], 9).tolist()):
            m = np.isclose(c["load_N"], load) & np.isclose(c[other], o)
            if m.sum() >= 2 and np.ptp(c[x][m]) > 0:
                yield load, o, m


def overlay_figure(dirs, mf: MagicFormula, path: str | Path, title: str = "") -> Path:
    """The four-panel overlay of the module docstring; returns the path written."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .plot import DPI
    from .plot import _Writer as Writer

    raw = _curves(dirs)
    if not raw:
        raise ValueError("no curve.csv with data in the given directories")
    split = [_split_camber(c) for c in raw]
    curves = [c0 for c0, _ in split if len(c0["load_N"])]
    cambered = [cg for _, cg in split if cg is not None]
    fig = Figure(figsize=(12.8, 13.5 if cambered else 9.0), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(3 if cambered else 2, 2)
    (ax_x, ax_y), (ax_m, ax_c) = axes[0], axes[1]
    loads = sorted({float(v) for c in raw for v in np.round(c["load_N"], 6)})
    colour = {L: f"C{i % 10}" for i, L in enumerate(loads)}
    nominal = min(loads, key=lambda L: abs(L - mf.fz0_N))
    combined = []
    for c in curves:
        for load, angle, m in _series(c, "slip", "slip_angle_deg"):
            order = np.argsort(c["slip"][m])
            s = c["slip"][m][order]
            ss = np.linspace(s.min(), s.max(), 200)
            r = mf.evaluate(load, -ss, math.radians(angle))
            if angle:
                if load == nominal:
                    combined.append((angle, s, c["mu_x"][m][order], c["mu_y"][m][order], ss, r))
                continue
            ax_x.plot(s, c["mu_x"][m][order], "o", ms=3, color=colour[load], label=f"{load / 1e3:g} kN")
            ax_x.plot(ss, -r.fx_N / load, "-", lw=1, color=colour[load])
        for load, slip, m in _series(c, "slip_angle_deg", "slip"):
            if slip != 0.0:
                continue
            order = np.argsort(c["slip_angle_deg"][m])
            a = c["slip_angle_deg"][m][order]
            aa = np.linspace(a.min(), a.max(), 200)
            r = mf.evaluate(load, 0.0, np.radians(aa))
            ax_y.plot(a, c["mu_y"][m][order], "o", ms=3, color=colour[load], label=f"{load / 1e3:g} kN")
            ax_y.plot(aa, -r.fy_N / load, "-", lw=1, color=colour[load])
            ax_m.plot(a, c["Mz_Nm"][m][order], "o", ms=3, color=colour[load], label=f"{load / 1e3:g} kN")
            ax_m.plot(aa, r.mz_Nm, "-", lw=1, color=colour[load])
    for i, (angle, s, mux, muy, ss, r) in enumerate(sorted(combined, key=lambda t: t[0])):
        col = f"C{i % 10}"
        ax_c.plot(s, mux, "o", ms=3, color=col, label=rf"$\mu_x$, $\theta$ = {angle:g} deg")
        ax_c.plot(ss, -r.fx_N / nominal, "-", lw=1, color=col)
        ax_c.plot(s, muy, "s", ms=3, color=col, mfc="none", label=rf"$\mu_y$, $\theta$ = {angle:g} deg")
        ax_c.plot(ss, -r.fy_N / nominal, "--", lw=1, color=col)
    cam_axes = tuple(axes[2]) if cambered else ()
    if cambered:
        _camber_panels(cambered + curves, mf, nominal, *cam_axes)
    ax_x.set(xlabel="slip s (> 0 braking)", ylabel=r"$\mu_x = -F_x/F_N$", title=r"pure longitudinal ($\theta$ = 0)")
    ax_y.set(xlabel=r"slip angle $\theta$ (deg)", ylabel=r"$\mu_y = -F_y/F_N$", title="pure lateral (s = 0)")
    ax_m.set(xlabel=r"slip angle $\theta$ (deg)", ylabel=r"$M_z$ (N m)", title="aligning moment (s = 0)")
    ax_c.set(xlabel="slip s (> 0 braking)", ylabel=r"$\mu_x$, $\mu_y$",
             title=f"combined slip at {nominal / 1e3:g} kN")
    for ax in (ax_x, ax_y, ax_m, ax_c) + cam_axes:
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize="x-small")
    fig.suptitle(title or f"mjtire (points) and {Path(mf.name).name or 'MF 6.1'} (lines)")
    path = Path(path)
    w = Writer(path.parent)
    return w.save(fig, path.name)


def _camber_panels(curves, mf: MagicFormula, nominal: float, ax_g, ax_gm) -> None:
    """mu_y and M_z against slip angle at the nominal load and s = 0, one colour per camber."""
    pts = {}
    for c in curves:
        cam = c.get("camber_deg", np.zeros_like(c["load_N"]))  # a curve without the column: camber 0
        m0 = np.isclose(c["load_N"], nominal) & np.isclose(c["slip"], 0.0)
        for g in np.unique(np.round(cam[m0], 9)):
            m = m0 & np.isclose(cam, g)
            a, y, z = pts.get(float(g), (np.empty(0),) * 3)
            pts[float(g)] = (np.r_[a, c["slip_angle_deg"][m]], np.r_[y, c["mu_y"][m]], np.r_[z, c["Mz_Nm"][m]])
    for i, g in enumerate(sorted(pts)):
        a, y, z = pts[g]
        if len(a) < 2:
            continue
        order = np.argsort(a)
        aa = np.linspace(a.min(), a.max(), 200)
        r = mf.evaluate(nominal, 0.0, np.radians(aa), -math.radians(g))  # MF gamma = -camber
        col = f"C{i % 10}"
        ax_g.plot(a[order], y[order], "o", ms=3, color=col, label=f"camber {g:g} deg")
        ax_g.plot(aa, -r.fy_N / nominal, "-", lw=1, color=col)
        ax_gm.plot(a[order], z[order], "o", ms=3, color=col, label=f"camber {g:g} deg")
        ax_gm.plot(aa, r.mz_Nm, "-", lw=1, color=col)
    ax_g.set(xlabel=r"slip angle $\theta$ (deg)", ylabel=r"$\mu_y = -F_y/F_N$",
             title=f"camber (> 0 leaning left), s = 0, {nominal / 1e3:g} kN")
    ax_gm.set(xlabel=r"slip angle $\theta$ (deg)", ylabel=r"$M_z$ (N m)",
              title=f"aligning moment with camber, {nominal / 1e3:g} kN")
