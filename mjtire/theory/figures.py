"""Figures for mjtire.theory (matplotlib imported lazily, Agg backend)."""
from __future__ import annotations

__all__ = ["single_block_figure", "branches_figure"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def single_block_figure(result, path: str) -> str:
    """PNG: shear stress against time (full theory solid, cold-hot law dashed) for
    each slip, and the two mu-slip curves. Returns ``path``."""
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    cmap = plt.get_cmap("viridis")
    n = len(result.slips)
    for i, s in enumerate(result.slips):
        c = cmap(i / max(n - 1, 1))
        a.plot(result.t[i] * 1e3, result.tau_full[i] / 1e6, color=c, lw=1.4, label=f"s={s:g}")
        a.plot(result.t[i] * 1e3, result.tau_law[i] / 1e6, color=c, lw=1.0, ls="--")
    a.set_xlabel("time in footprint (ms)")
    a.set_ylabel("shear stress (MPa)")
    a.set_title(f"one block, v_c={result.params.v_c_mps:g} m/s, T0={result.params.T0_C:g} C\n"
                "solid: full flash-temperature theory, dashed: cold-hot law", fontsize=9)
    a.legend(fontsize=7, ncol=2)
    b.plot(result.slips, result.mu_full, "o-", label="full theory")
    b.plot(result.slips, result.mu_law, "s--", label=f"cold-hot law (r0 = {result.r0_m * 1e3:.2g} mm)")
    b.set_xscale("log")
    b.set_xlabel("slip s")
    b.set_ylabel("mu")
    b.set_title(f"D = {result.D_m * 1e3:.2f} mm, max |diff| = {result.max_abs_difference:.3f}", fontsize=9)
    b.legend(fontsize=8)
    b.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def branches_figure(branches: list, path: str) -> str:
    """PNG of mu_cold (dashed) and mu_hot (solid) against log10 v for each temperature."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    cmap = plt.get_cmap("plasma")
    for i, b in enumerate(branches):
        c = cmap(i / max(len(branches) - 1, 1))
        ax.plot(b.v_mps, b.mu_cold, ls="--", color=c)
        ax.plot(b.v_mps, b.mu_hot, color=c, label=f"{b.T0_C:g} C")
    ax.set_xscale("log")
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel("mu (dashed cold, solid hot)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
