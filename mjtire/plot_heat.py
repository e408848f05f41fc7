"""`mjtire plot` figures of transient heat runs (`kind = "transient"`, mjtire.transient).

- `hysteresis.png`: mu_x against slip of every run whose slip rises and falls
  again, the rising half solid and the falling half dashed, one colour per run
  (labelled with its start temperature): the indoor mu-slip hysteresis loop.
- `heat_<name>.png`: a run's tread temperatures (surface mean and hottest
  cell, bulk, carcass; C) and its friction (mu_y when the slip angle is held,
  else mu_x) against time.
"""

from __future__ import annotations

import json

import numpy as np

TRANSIENT_KEYS = ("t_s", "slip", "mu_x", "mu_y", "surface_C", "surface_max_C", "bulk_C", "carcass_C")


def is_transient_run(ts: dict[str, np.ndarray] | None) -> bool:
    """A transient rig run's timeseries (temperatures, no car speed)."""
    return ts is not None and all(k in ts for k in TRANSIENT_KEYS) and "v_c_mps" not in ts


def is_loop(ts: dict[str, np.ndarray]) -> bool:
    """The slip rises to a peak and falls back below half of it."""
    s = np.abs(ts["slip"])
    k = int(np.argmax(s))
    return s[k] > 1e-6 and 0 < k < len(s) - 1 and s[-1] < 0.5 * s[k]


def start_label(d) -> str:
    """'<name>, from 20 C' (the summary's initial surface temperature; heat off: 'heat off')."""
    try:
        th = json.loads((d.path / "summary.json").read_text()).get("thermal") or {}
    except (OSError, ValueError):
        th = {}
    if th.get("enabled") is False:
        return f"{d.label}, heat off"
    t0 = (th.get("initial") or {}).get("surface_C")
    return f"{d.label}, from {t0:.0f} C" if isinstance(t0, (int, float)) else d.label


def plot_hysteresis(w, dirs) -> None:
    """hysteresis.png: every loop's rising (solid) and falling (dashed) half."""
    fig, axes = w.figure("hysteresis.png")
    ax = axes[0, 0]
    for i, d in enumerate(dirs):
        ts = d.timeseries
        k = int(np.argmax(np.abs(ts["slip"])))
        colour = f"C{i % 10}"
        label = start_label(d)
        ax.plot(ts["slip"][:k + 1], ts["mu_x"][:k + 1], color=colour, lw=1.2, label=f"{label}: slip rising")
        ax.plot(ts["slip"][k:], ts["mu_x"][k:], color=colour, lw=1.2, ls="--", label=f"{label}: slip falling")
    ax.set_xlabel("braking slip s")
    ax.set_ylabel(r"$\mu_x = -F_x / F_z$")
    ax.set_title("mu-slip hysteresis: slip raised and lowered, the tread heating")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="lower center")
    w.save(fig, "hysteresis.png")


def plot_heat_traces(w, d, slug: str) -> None:
    """heat_<slug>.png: temperatures and friction against time."""
    ts = d.timeseries
    name = f"heat_{slug}.png"
    fig, axes = w.figure(name, 2, 1, sharex=True)
    a, b = axes[0, 0], axes[1, 0]
    for key, label in (("surface_max_C", "surface, hottest cell"), ("surface_C", "surface, mean"),
                       ("bulk_C", "bulk, mean"), ("carcass_C", "carcass")):
        a.plot(ts["t_s"], ts[key], lw=1.2, label=label)
    a.set_ylabel("temperature (C)")
    a.set_title(f"{start_label(d)}: tread temperatures and friction")
    a.grid(alpha=0.3)
    a.legend(fontsize="small")
    held_angle = "slip_angle_deg" in ts and np.ptp(ts["slip"]) < 1e-9 and np.max(np.abs(ts["slip_angle_deg"])) > 0
    key, label = ("mu_y", r"$\mu_y = -F_y / F_z$") if held_angle else ("mu_x", r"$\mu_x = -F_x / F_z$")
    b.plot(ts["t_s"], ts[key], lw=1.0, color="k")
    b.set_ylabel(label)
    b.set_xlabel("t (s)")
    b.grid(alpha=0.3)
    w.save(fig, name)
