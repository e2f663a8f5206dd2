"""Convergence and wall time of the Basilisk model against both continuum models (not a test).

Prints (markdown) the tables of docs/basilisk-model.md:
(1) the first clamped frequency of analytic_cantilever_modes (10 m boom, 1e9 kg hub, gravity off) vs links per
    boom: the linear chain's eigenvalue, the frequency fitted from the Basilisk run, the error against
    Euler-Bernoulli (beta1 = 1.8751) and the fitted order;
(2) the flexible Fig. 3 case (gg_pitch_impulse_fixed_flexible, fixed 100 m booms) over one orbit vs links per boom:
    tip deflection, pitch peak, the differences to the reference model (2 modes per direction) and to the Exudyn
    model (8 elements), and the wall times, with the reference model's wall time of the same run as the ratio.
(3) the paper's fixed-length claims (docs/paper-reproduction.md) measured by the reference model and the Basilisk
    model at 4 and 8 links.
Usage: python benchmarks/bench_basilisk.py [--links 2 4 8 16] [--fig3-links 2 4 8] [--orbits 1.0] [--skip-exudyn]
       [--claims-links 4 8] [--only frequencies|fig3|claims]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))  # conftest.fit_sinusoids
sys.path.insert(1, str(Path(__file__).parents[1]))  # the source tree, until basilisk_model is an installed package
from machine import describe  # noqa: E402

import scenarios  # noqa: E402
from basilisk_model import BasiliskOptions  # noqa: E402
from basilisk_model import simulate as bsk_simulate  # noqa: E402
from basilisk_model.chain import planar_chain_frequencies  # noqa: E402
from scenarios.shapes import BETA1  # noqa: E402


def frequencies(links: list[int], duration_s: float) -> None:
    from conftest import fit_sinusoids

    sc = scenarios.load("analytic_cantilever_modes", overrides=[f"output.duration_s={duration_s}"])
    b = sc.booms[0]
    L, rho, EI = b.length_start_m, b.density_kgpm, b.bending_stiffness_v_Nm2
    w_eb = BETA1**2 / L**2 * np.sqrt(EI / rho)
    print(f"\n### First clamped frequency ({sc.name}, {duration_s:g} s runs; Euler-Bernoulli {w_eb:.6f} rad/s)\n")
    print(
        "| links | chain eigenvalue [rad/s] | Basilisk run [rad/s] | error vs E-B | order "
        "| uniform springs EI/l | wall [s] |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|")
    prev = None
    for n in links:
        w_chain = planar_chain_frequencies(n, L, rho, EI, "half_segment")[0]
        w_uni = planar_chain_frequencies(n, L, rho, EI, "uniform")[0]
        t0 = time.perf_counter()
        df = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=n))
        wall = time.perf_counter() - t0
        w_fit = fit_sinusoids(df["t_s"].to_numpy(), df["boom1_tip_v_m"].to_numpy(), 1)[0]
        err = w_fit / w_eb - 1.0
        order = "" if prev is None else f"{np.log2(prev[1] / abs(err)) / np.log2(n / prev[0]):.2f}"
        print(
            f"| {n} | {w_chain:.6f} | {w_fit:.6f} | {100 * err:+.3f} % | {order} | {100 * (w_uni / w_eb - 1):+.2f} % "
            f"| {wall:.1f} |"
        )
        prev = (n, abs(err))


def fig3(links: list[int], orbits: float, exudyn: bool) -> None:
    import reference_model

    sc = scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=[f"output.duration_orbits={orbits}"])
    t0 = time.perf_counter()
    ref = reference_model.simulate(sc)
    wall_ref = time.perf_counter() - t0
    t0 = time.perf_counter()
    ref = reference_model.simulate(sc)  # the second call: numba compiled
    wall_ref = min(wall_ref, time.perf_counter() - t0)
    others = {"reference (2 modes)": (ref, wall_ref)}
    if exudyn:
        import exudyn_model

        t0 = time.perf_counter()
        exu = exudyn_model.simulate(sc)
        others["Exudyn (8 elements)"] = (exu, time.perf_counter() - t0)
    print(f"\n### Flexible Fig. 3 ({sc.name}), {orbits:g} orbit ({sc.times_s()[-1]:.0f} s)\n")
    for name, (df, wall) in others.items():
        tip = df["boom1_tip_v_m"].to_numpy()
        print(
            f"- {name}: tip v min {tip.min():+.4f} m, max {tip.max():+.4f} m, at the end {tip[-1]:+.4f} m; "
            f"pitch peak {np.degrees(df['pitch_rad'].max()):.4f} deg; wall {wall:.2f} s"
        )
    print()
    head = "| links | step [s] | tip v min [m] | tip v end [m] | pitch peak [deg] |"
    sep = "|---:|---:|---:|---:|---:|"
    for name in others:
        head += f" max abs tip diff / peak vs {name} | max abs pitch diff vs {name} [deg] |"
        sep += "---:|---:|"
    head += " wall [s] | x reference | wall per orbit [s] |"
    sep += "---:|---:|---:|"
    print(head)
    print(sep)
    for n in links:
        t0 = time.perf_counter()
        df = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=n))
        wall = time.perf_counter() - t0
        tip = df["boom1_tip_v_m"].to_numpy()
        row = (
            f"| {n} | {df.attrs['model_settings']['dynamics_step_s']:.3g} | {tip.min():+.4f} | {tip[-1]:+.4f} "
            f"| {np.degrees(df['pitch_rad'].max()):.4f} |"
        )
        for other, _ in others.values():
            o_tip = other["boom1_tip_v_m"].to_numpy()
            d_tip = np.max(np.abs(tip - o_tip)) / np.max(np.abs(o_tip))
            d_pitch = np.degrees(np.max(np.abs(df["pitch_rad"].to_numpy() - other["pitch_rad"].to_numpy())))
            row += f" {100 * d_tip:.2f} % | {d_pitch:.2e} |"
        row += f" {wall:.1f} | {wall / wall_ref:.0f} | {wall / orbits:.0f} |"
        print(row, flush=True)


def _onset_orbit(df) -> float:
    """First orbit fraction where |roll| or |yaw| exceeds 60 deg (the suite's instability onset), inf if never."""
    big = (np.abs(df["roll_rad"]) > np.radians(60.0)) | (np.abs(df["yaw_rad"]) > np.radians(60.0))
    return float(df["orbit_fraction"][big].iloc[0]) if big.any() else float("inf")


def claims(links: list[int]) -> None:
    """The paper's fixed-length claims (docs/paper-reproduction.md), measured by the Basilisk model and the
    reference model with the same rules."""
    from conftest import fit_sinusoids

    import reference_model

    def peak_deg(col: str, until: float = 1.0):
        return lambda d: float(np.degrees(np.abs(d[col][d["orbit_fraction"] <= until + 1e-12]).max()))

    def tip_freq(d) -> float:
        return float(fit_sinusoids(d["t_s"].to_numpy(), d["boom1_tip_v_m"].to_numpy(), 1)[0])

    rows = [
        ("3a", "gg_pitch_impulse_fixed_flexible", "peak /pitch/ [deg]", peak_deg("pitch_rad")),
        ("3b", "gg_pitch_impulse_fixed_flexible", "peak /roll/ [deg]", peak_deg("roll_rad")),
        ("4", "gg_roll_impulse_fixed_flexible", "onset [orbit]", _onset_orbit),
        ("4r", "gg_roll_impulse_fixed_rigid", "onset [orbit]", _onset_orbit),
        ("7s", "gg_tip_planar_symmetric", "peak /pitch/ [deg]", peak_deg("pitch_rad")),
        ("7a", "gg_tip_planar_antisymmetric", "peak /pitch/ [deg]", peak_deg("pitch_rad")),
        ("7o", "gg_tip_planar_one_boom", "peak /pitch/ [deg]", peak_deg("pitch_rad")),
        ("8s", "gg_tip_3d_symmetric", "peak /roll/, first half orbit [deg]", peak_deg("roll_rad", 0.5)),
        ("8b", "gg_tip_3d_antisymmetric", "peak /pitch/ [deg]", peak_deg("pitch_rad")),
        ("8a", "gg_tip_3d_one_boom", "onset [orbit]", _onset_orbit),
    ]
    print("\n### The paper's fixed-length claims\n")
    head = "| # | scenario | quantity | reference |" + "".join(f" basilisk {n} links |" for n in links)
    print(head)
    print("|---|---|---|---:|" + "---:|" * len(links))
    cache: dict[tuple[str, int], object] = {}
    for tag, name, what, measure in rows:
        sc = scenarios.load(name)
        ref = reference_model.simulate(sc)
        out = f"| {tag} | {name} | {what} | {measure(ref):.4g} |"
        for n in links:
            key = (name, n)
            if key not in cache:
                try:
                    cache[key] = bsk_simulate(sc, options=BasiliskOptions(links_per_boom=n))
                except Exception as exc:  # a diverged run: report it in the table
                    cache[key] = exc
            df = cache[key]
            out += f" {measure(df):.4g} |" if not isinstance(df, Exception) else f" failed: {df} |"
        print(out, flush=True)
        if tag == "7a":
            sym = scenarios.load("gg_tip_planar_symmetric")
            r = tip_freq(ref) / tip_freq(reference_model.simulate(sym))
            line = f"| 7f | antisymmetric / symmetric | tip frequency ratio [-] | {r:.4g} |"
            for n in links:
                a, b = cache[(name, n)], cache[("gg_tip_planar_symmetric", n)]
                line += f" {tip_freq(a) / tip_freq(b):.4g} |"
            print(line, flush=True)
        if tag == "3b":
            rig = scenarios.load("gg_pitch_impulse_fixed_rigid")
            r_rig = reference_model.simulate(rig)
            b_rig = bsk_simulate(rig)
            line = f"| 3c | flexible - rigid | max /pitch difference/ [deg] | {_dpitch(ref, r_rig):.4g} |"
            for n in links:
                line += f" {_dpitch(cache[(name, n)], b_rig):.4g} |"
            print(line, flush=True)


def _dpitch(a, b) -> float:
    return float(np.degrees(np.max(np.abs(a["pitch_rad"].to_numpy() - b["pitch_rad"].to_numpy()))))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--links", type=int, nargs="+", default=[2, 4, 8, 16])
    ap.add_argument("--fig3-links", type=int, nargs="+", default=[2, 4, 8])
    ap.add_argument("--orbits", type=float, default=1.0)
    ap.add_argument("--freq-duration", type=float, default=30.0)
    ap.add_argument("--skip-exudyn", action="store_true")
    ap.add_argument(
        "--claims-links", type=int, nargs="*", default=[4, 8], help="links for the claims table (none: skip)"
    )
    ap.add_argument("--only", choices=["frequencies", "fig3", "claims"], default=None)
    args = ap.parse_args()
    print(f"machine: {describe()}")
    if args.only in (None, "frequencies"):
        frequencies(args.links, args.freq_duration)
    if args.only in (None, "fig3"):
        fig3(args.fig3_links, args.orbits, not args.skip_exudyn)
    if args.only in (None, "claims") and args.claims_links:
        claims(args.claims_links)


if __name__ == "__main__":
    main()
