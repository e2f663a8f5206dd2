"""Matplotlib figures of a comparison: a pair's two trajectories overlaid and their differences over time, what
each model computed before a failure, and the distance of two models under refinement."""

from __future__ import annotations

import io
from typing import TYPE_CHECKING

import numpy as np

from comparisons.core.align import Aligned

if TYPE_CHECKING:
    import pandas as pd


def _figure(nrows: int, height: float = 2.3):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, 1, figsize=(9.0, height * nrows), sharex=True, squeeze=False)
    # fixed margins (in inches, so the same for any panel count) instead of tight_layout, which measured 0.33 s of
    # a scenario's 0.73 s of plots: every panel's labels fit in them
    top, bottom, total = 0.35, 0.45, height * nrows
    fig.subplots_adjust(
        left=0.115, right=0.98, top=1.0 - top / total, bottom=bottom / total, hspace=0.12 + 0.25 / height
    )
    return plt, fig, axes[:, 0]


def _png(plt, fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def _panels(aligned: Aligned) -> list[tuple[str, list[str], float, str]]:
    """(title, channels, display factor, unit) of each panel."""
    booms = sorted({c.split("_")[0] for c in aligned.channels if c.startswith("boom")})
    tips = [c for c in aligned.channels if "_tip_" in c]
    panels = [
        ("roll", ["roll_rad"], 180 / np.pi, "deg"),
        ("yaw", ["yaw_rad"], 180 / np.pi, "deg"),
        ("pitch", ["pitch_rad"], 180 / np.pi, "deg"),
        ("body rates", ["omega_x_radps", "omega_y_radps", "omega_z_radps"], 1.0, "rad/s"),
    ]
    if tips:
        panels.append(("tip deflections", tips, 1.0, "m"))
    if booms:
        panels.append(("deployed length", [f"{b}_length_m" for b in booms], 1.0, "m"))
    panels.append(("angular momentum about CM", ["H_x_Nms", "H_y_Nms", "H_z_Nms"], 1.0, "N m s"))
    return panels


def overlay_png(aligned: Aligned, title: str) -> bytes:
    """Each panel: model a solid, model b dashed, against orbit fraction; the window end marked."""
    panels = _panels(aligned)
    plt, fig, axes = _figure(len(panels))
    x = aligned.a.orbit_fraction.to_numpy()
    x_end = float(np.interp(aligned.window_end_s, aligned.t_s, x))
    for ax, (name, cols, factor, unit) in zip(axes, panels):
        for k, c in enumerate(cols):
            ax.plot(x, aligned.a[c] * factor, color=f"C{k}", lw=1.2, label=f"{c} ({aligned.model_a})")
            ax.plot(x, aligned.b[c] * factor, color=f"C{k}", lw=1.2, ls="--", label=f"{c} ({aligned.model_b})")
        ax.set_ylabel(f"{name} [{unit}]")
        if x_end < x[-1]:
            ax.axvline(x_end, color="k", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
        if len(cols) <= 3:
            ax.legend(fontsize=7, ncol=2, loc="upper right")  # "best" searches the data: slow on long runs
    axes[0].set_title(f"{title}: {aligned.model_a} (solid) vs {aligned.model_b} (dashed)", fontsize=10)
    axes[-1].set_xlabel("orbit fraction")
    return _png(plt, fig)


def error_png(aligned: Aligned, title: str) -> bytes:
    """Differences b - a over time (angles in degrees), inside the comparison window."""
    panels = [p for p in _panels(aligned) if p[0] != "deployed length"]
    plt, fig, axes = _figure(len(panels), height=1.9)
    m = aligned.window
    x = aligned.a.orbit_fraction.to_numpy()[m]
    for ax, (name, cols, factor, unit) in zip(axes, panels):
        for k, c in enumerate(cols):
            ax.plot(x, aligned.errors[c].to_numpy()[m] * factor, color=f"C{k}", lw=1.0, label=c)
        ax.set_ylabel(f"d {name} [{unit}]", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=3, loc="upper right")
    axes[0].set_title(f"{title}: {aligned.model_b} - {aligned.model_a}", fontsize=10)
    axes[-1].set_xlabel("orbit fraction")
    return _png(plt, fig)


def convergence_png(rows: list[dict], title: str) -> bytes:
    """Distance between the models against the refinement parameter, one line per refined quantity."""
    plt, fig, axes = _figure(1, height=3.6)
    ax = axes[0]
    studies = sorted({r["study"] for r in rows})
    for k, s in enumerate(studies):
        pts = [r for r in rows if r["study"] == s and r["distance"] is not None]
        ax.loglog([r["resolution"] for r in pts], [r["distance"] for r in pts], "o-", color=f"C{k}", label=s)
    ax.set_xlabel("resolution (modes, elements, or 1 / time step) [-]")
    ax.set_ylabel("worst normalized distance [-]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    return _png(plt, fig)


def failure_png(title: str, frames: dict[str, pd.DataFrame], failures: dict[str, tuple[float | None, str]]) -> bytes:
    """What each model computed (a failed model's partial trajectory ends early), its failure time marked.

    ``frames``: model -> trajectory (full or partial); ``failures``: model -> (failure time [s] or None, reason).
    """
    panels = [
        ("roll", ["roll_rad"], 180 / np.pi, "deg"),
        ("yaw", ["yaw_rad"], 180 / np.pi, "deg"),
        ("pitch", ["pitch_rad"], 180 / np.pi, "deg"),
        ("body rates", ["omega_x_radps", "omega_y_radps", "omega_z_radps"], 1.0, "rad/s"),
    ]
    tips = sorted({c for df in frames.values() for c in df.columns if "_tip_" in c and c.startswith("boom")})
    if tips:
        panels.append(("tip deflections", tips, 1.0, "m"))
    plt, fig, axes = _figure(len(panels))
    styles = ["-", "--", ":", "-."]
    for ax, (name, cols, factor, unit) in zip(axes, panels):
        for j, (model, df) in enumerate(frames.items()):
            for k, c in enumerate(cols):
                if c in df and len(df):
                    ax.plot(df.t_s, df[c] * factor, color=f"C{k}", lw=1.1, ls=styles[j % 4], label=f"{c} ({model})")
        for model, (t_fail, _) in failures.items():
            if t_fail is not None and np.isfinite(t_fail):
                j = list(frames).index(model) if model in frames else 0
                ax.axvline(t_fail, color="k", lw=1.0, ls=styles[j % 4])
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(alpha=0.3)
        if len(cols) * len(frames) <= 6:
            ax.legend(fontsize=7, ncol=2, loc="upper right")  # "best" searches the data: slow on long runs
    what = "; ".join(
        f"{m} failed at t = {t:.6g} s" if t is not None and np.isfinite(t) else f"{m} failed before any output"
        for m, (t, _) in failures.items()
    )
    axes[0].set_title(f"{title}: {what}", fontsize=9)
    axes[-1].set_xlabel("t [s]")
    return _png(plt, fig)
