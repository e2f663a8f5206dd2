"""Figure pages like Lips & Modi's Figs. 3-11 from a run's stored trajectories: one PNG per figure (a panel per
quantity against orbit fraction, a colour per scenario, a line style per model) and an HTML page with every figure
and the claims table.

Every model of the run is drawn, in the run's order (the reference first, solid).
"""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import TYPE_CHECKING

from comparisons.studies.paper.measures import DEG
from comparisons.studies.paper.runs import Runs
from scenarios import trajectory
from scenarios.atomic import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: figure key -> (title, scenarios drawn, channels: one panel each)
FIGURES: dict[str, tuple[str, list[str], list[str]]] = {
    "fig3": ("Fig. 3: pitch impulse, rigid vs flexible, deploying vs fixed",
             ["gg_pitch_impulse_fixed_rigid", "gg_pitch_impulse_fixed_flexible", "gg_pitch_impulse_deploying_rigid",
              "gg_pitch_impulse_deploying_flexible"], ["roll_rad", "yaw_rad", "pitch_rad", "boom1_tip_v_m"]),
    "fig4": ("Fig. 4: roll impulse, fixed booms, rigid vs flexible",
             ["gg_roll_impulse_fixed_rigid", "gg_roll_impulse_fixed_flexible"],
             ["roll_rad", "yaw_rad", "pitch_rad", "boom1_tip_w_m"]),
    "fig5": ("Fig. 5: roll impulse, deploying booms, rigid vs flexible",
             ["gg_roll_impulse_deploying_rigid", "gg_roll_impulse_deploying_flexible"],
             ["roll_rad", "yaw_rad", "pitch_rad", "boom1_tip_w_m"]),
    "fig6": ("Fig. 6: magnitude of the roll impulse",
             ["gg_roll_rate_0p25", "gg_roll_rate_0p5", "gg_roll_rate_1p0"], ["roll_rad", "yaw_rad", "pitch_rad"]),
    "fig7": ("Fig. 7: 5 % tip displacements (planar)",
             ["gg_tip_planar_symmetric", "gg_tip_planar_antisymmetric", "gg_tip_planar_one_boom"],
             ["pitch_rad", "boom1_tip_v_m"]),
    "fig8": ("Fig. 8: 1 % tip displacements, three-axis response",
             ["gg_tip_3d_one_boom", "gg_tip_3d_antisymmetric", "gg_tip_3d_symmetric"],
             ["roll_rad", "yaw_rad", "pitch_rad", "boom1_tip_v_m"]),
    "fig9": ("Fig. 9: spinning deployment, rigid vs flexible", ["spin_deploy_rigid", "spin_deploy_flexible"],
             ["roll_rad", "yaw_rad", "omega_z_radps", "boom1_tip_v_m"]),
    "fig10": ("Fig. 10: spinning deployment, boom 1 displaced", ["spin_deploy_boom1_displaced"],
              ["roll_rad", "yaw_rad", "omega_z_radps", "boom1_tip_v_m"]),
    "fig11": ("Fig. 11: spinning deployment, roll/yaw impulse", ["spin_deploy_roll_yaw_impulse"],
              ["roll_rad", "yaw_rad", "omega_x_radps", "omega_y_radps", "omega_z_radps"]),
}  # fmt: skip

#: the first models' line styles, by name; later models get dashes of their own length
NAMED_STYLES: tuple[tuple[str, str], ...] = (("solid", "-"), ("dashed", "--"), ("dotted", ":"), ("dash-dotted", "-."))


def line_style(k: int) -> tuple[str, str | tuple[float, tuple[float, float]]]:
    """The name and the matplotlib line style of the run's k-th model (k = 0: the reference, solid): a style of its
    own for every model."""
    if k < len(NAMED_STYLES):
        return NAMED_STYLES[k]
    n = 6 + 2 * (k - len(NAMED_STYLES))
    return f"{n}-point dashes", (0.0, (float(n), 2.0))


def figure(runs: dict[str, Runs], title: str, names: list[str], channels: list[str]) -> Figure:
    """The paper's quantities against orbit fraction: one panel per channel, a colour per scenario, a line style per
    model, every model of ``runs`` in its order (``load_runs``: the run's, the reference first)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = list(runs)
    fig, axes = plt.subplots(len(channels), 1, figsize=(9.0, 2.2 * len(channels)), sharex=True, squeeze=False)
    for ax, ch in zip(axes[:, 0], channels):
        factor, unit = (DEG, "deg") if ch.endswith("_rad") else (1.0, trajectory.column_unit(ch))
        for k, name in enumerate(names):
            for j, m in enumerate(models):
                df = runs[m].get(name)
                if df is not None:
                    ax.plot(df.orbit_fraction, df[ch] * factor, ls=line_style(j)[1], color=f"C{k}", lw=1.1,
                            label=f"{name} ({m})")  # fmt: skip
        ax.set_ylabel(f"{ch.removesuffix('_rad')} [{unit}]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=6, ncol=2)
    styles = ", ".join(f"{m} {line_style(j)[0]}" for j, m in enumerate(models))
    axes[0, 0].set_title(f"{title} ({styles})", fontsize=9)
    axes[-1, 0].set_xlabel("orbit fraction")
    fig.tight_layout()
    return fig


def figure_png(runs: dict[str, Runs], title: str, names: list[str], channels: list[str]) -> bytes:
    """:func:`figure` as PNG bytes."""
    import io

    import matplotlib.pyplot as plt

    fig = figure(runs, title, names, channels)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=85)
    plt.close(fig)
    return buf.getvalue()


def write_figure_pages(out: Path, runs: dict[str, Runs], table: str) -> Path:
    """``out/FIG.png`` for every figure with a run of one of its scenarios, and ``out/index.html``: every figure and
    the claims ``table``. Returns the page's path."""
    models = list(runs)
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>Lips &amp; Modi figures</title>",
             "<style>body{font-family:system-ui;margin:2em;max-width:1100px}img{max-width:100%}</style></head><body>",
             f"<h1>Lips &amp; Modi, Figs. 3-11, reproduced by {html.escape(', '.join(models))}</h1>"]  # fmt: skip
    for key, (title, names, channels) in FIGURES.items():
        present = [n for n in names if any(n in runs[m] for m in models)]
        if not present:
            continue
        png = figure_png(runs, title, present, channels)
        atomic_write_bytes(out / f"{key}.png", png)
        parts.append(f"<h2>{html.escape(title)}</h2><img alt='{key}' src='data:image/png;base64,"
                     f"{base64.b64encode(png).decode()}'>")  # fmt: skip
    parts.append("<h2>Claims</h2><pre>" + html.escape(table) + "</pre></body></html>")
    page = out / "index.html"
    atomic_write_bytes(page, "\n".join(parts).encode())
    return page
