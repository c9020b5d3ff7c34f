"""The report's figures (matplotlib, Agg).  Every axis has a label with units."""
from __future__ import annotations

from pengu.files import save_figure  # all-or-nothing figure files
from pengu.study import COM_RATIOS

from pathlib import Path

import numpy as np

from .analysis import heat_planes

COM_COLOURS = dict(zip(COM_RATIOS, ("#1b9e77", "#d95f02", "#7570b3")))   # low, middle, high COM
GAIT_STYLE = {"U": ("-", "o"), "R": ("--", "s")}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 130, "font.size": 10,
                         "axes.grid": True, "grid.alpha": 0.3})
    return plt


def _style(row: dict) -> dict:
    ls, marker = GAIT_STYLE.get(row["gait"], ("-", "o"))
    colour = COM_COLOURS.get(round(row["com_ratio"], 2), "k")
    return {"linestyle": ls, "marker": marker, "color": colour}


def _label(row: dict) -> str:
    return f"{row['config']} (gait {row['gait']}, COM {row['com_ratio']:.2f})"


def _by_config(summary: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for r in summary:
        out.setdefault(r["config"], []).append(r)
    return out


def _legend(fig, ax) -> None:
    """One legend for the figure, below the axes, out of the data's way."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8, frameon=False)


def _int_y(ax) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.yaxis.set_major_locator(MaxNLocator(integer=True))


def _mu_axis(ax, summary):
    mus = sorted({r["mu"] for r in summary})
    ax.set_xticks(mus)
    ax.set_xlabel("floor friction μ [–]")
    if len(mus) == 1:
        ax.set_xlim(mus[0] - 0.1, mus[0] + 0.1)


def _finish_mu_figure(plt, fig, axes, summary, path) -> None:
    """Friction axis on every panel, one legend, save and close."""
    for ax in axes:
        _mu_axis(ax, summary)
    _legend(fig, axes[0])
    save_figure(fig, path, bbox_inches="tight")
    plt.close(fig)


def robust_region(summary: list[dict], path: Path, per_config_mu: int) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), layout="constrained")
    for cfg, rows in _by_config(summary).items():
        mu = [r["mu"] for r in rows]
        axes[0].plot(mu, [r["robust"] for r in rows], label=_label(rows[0]), **_style(rows[0]))
        axes[1].plot(mu, [r["successful"] for r in rows], label=_label(rows[0]), **_style(rows[0]))
    axes[0].set_ylabel("robust controllers [count]")
    axes[0].set_title("Robust-region size")
    axes[1].set_ylabel("successful controllers [count]")
    axes[1].set_title(f"Successful controllers (of {per_config_mu:,} per config and μ)")
    for ax in axes:
        _mu_axis(ax, summary)
        ax.set_ylim(bottom=0)
        _int_y(ax)
    _legend(fig, axes[0])
    save_figure(fig, path, bbox_inches="tight")
    plt.close(fig)
    return path


def top_speed(summary: list[dict], path: Path) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 5.2), layout="constrained")
    configs = list(_by_config(summary).items())
    for k, (cfg, rows) in enumerate(configs):
        dx = (k - (len(configs) - 1) / 2) * 0.012
        mu = np.array([r["mu"] for r in rows]) + dx
        mean = np.array([r["top5_speed_mean_m_s"] for r in rows])
        sd = np.array([r["top5_speed_sd_m_s"] for r in rows])
        lo = mean - np.array([r["top5_speed_min_m_s"] for r in rows])
        hi = np.array([r["top5_speed_max_m_s"] for r in rows]) - mean
        st = _style(rows[0])
        ax.errorbar(mu, mean, yerr=sd, capsize=4, label=_label(rows[0]), **st)
        ax.errorbar(mu, mean, yerr=[lo, hi], fmt="none", ecolor=st["color"], alpha=0.35, elinewidth=6)
    ax.set_ylabel("forward speed [m/s]")
    ax.set_title("Top 5 % successful controllers: mean ± SD (bars), min–max (shaded)")
    _finish_mu_figure(plt, fig, [ax], summary, path)
    return path


def success_heatmaps(cols: dict, summary: list[dict], path: Path) -> Path:
    plt = _plt()
    configs = list(_by_config(summary))
    mus = sorted({r["mu"] for r in summary})
    fig, axes = plt.subplots(len(configs), len(mus), figsize=(2.9 * len(mus) + 1.2, 2.3 * len(configs) + 0.6),
                             squeeze=False, sharex=True, sharey=True, layout="constrained")
    im = None
    for i, cfg in enumerate(configs):
        for j, mu in enumerate(mus):
            ax = axes[i][j]
            ax.grid(False)
            f_vals, p_vals, s, r = heat_planes(cols, cfg, mu)
            if f_vals.size == 0:
                ax.set_axis_off()
                continue
            dp = (p_vals[1] - p_vals[0]) if p_vals.size > 1 else 10.0
            df = (f_vals[1] - f_vals[0]) if f_vals.size > 1 else 0.05
            im = ax.imshow(s, origin="lower", aspect="auto", cmap="viridis", vmin=0, vmax=1,
                           extent=(p_vals[0] - dp / 2, p_vals[-1] + dp / 2, f_vals[0] - df / 2, f_vals[-1] + df / 2))
            fi, pi = np.nonzero(r > 0)
            if fi.size:
                ax.plot(p_vals[pi], f_vals[fi], "o", color="white", markeredgecolor="black", markeredgewidth=0.4, markersize=4)
            if i == 0:
                ax.set_title(f"μ = {mu:g}")
            if j == 0:
                ax.set_ylabel(f"{cfg}\nf [Hz]")
            if i == len(configs) - 1:
                ax.set_xlabel("hip phase φ [deg]")
    if im is not None:
        cb = fig.colorbar(im, ax=axes, shrink=0.5)
        cb.set_label("fraction of (A_leg, A_hip, offset) successful")
    fig.suptitle("Success over stride frequency × hip phase (white dots: robust controllers)")
    save_figure(fig, path, bbox_inches="tight")
    plt.close(fig)
    return path


def support_fractions(summary: list[dict], path: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.8), layout="constrained")
    for cfg, rows in _by_config(summary).items():
        mu = [r["mu"] for r in rows]
        st = _style(rows[0])
        axes[0].errorbar(mu, [r["duty_factor"] for r in rows], yerr=[r["duty_factor_sd"] for r in rows],
                         capsize=3, label=_label(rows[0]), **st)
        axes[1].plot(mu, [r["double_support_frac"] for r in rows], **st)
        axes[1].plot(mu, [r["double_support_from_D"] for r in rows], color=st["color"], marker="x",
                     linestyle="none", markersize=7)
        axes[2].plot(mu, [r["single_support_frac"] for r in rows], **st)
        axes[2].plot(mu, [r["single_support_from_D"] for r in rows], color=st["color"], marker="x",
                     linestyle="none", markersize=7)
    axes[0].set_ylabel("duty factor D [fraction of cycle]")
    axes[0].set_title("Duty factor (successful controllers, mean ± SD)")
    axes[1].set_ylabel("double support [fraction of cycle]")
    axes[1].set_title("Double support (x: 2D − 1)")
    axes[2].set_ylabel("single support [fraction of cycle]")
    axes[2].set_title("Single support (x: 2(1 − D))")
    _finish_mu_figure(plt, fig, list(axes), summary, path)
    return path


def lateral_shift(summary: list[dict], path: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), sharey=True, layout="constrained")
    for cfg, rows in _by_config(summary).items():
        mu = [r["mu"] for r in rows]
        st = _style(rows[0])
        axes[0].plot(mu, [1000 * r["com_lateral_amp_m"] for r in rows], label=_label(rows[0]), **st)
        axes[1].plot(mu, [1000 * r["torso_lateral_amp_m"] for r in rows], **st)
    axes[0].set_ylabel("lateral shift amplitude [mm]")
    axes[0].set_title("Whole-body COM (successful controllers)")
    axes[1].set_title("Torso COM (successful controllers)")
    _finish_mu_figure(plt, fig, list(axes), summary, path)
    return path
