"""Why the planar 10 % tip cases fail the whole-history comparison of ``docs/paper-converged.md``: the geometrically
exact ANCF cable has the beam's curvature nonlinearity, the reference model's linear bending (with the
foreshortening's inertia) has not, and the frequency difference that follows accumulates into a phase drift.

The truth is the third-order theory of the inextensible cantilever (``tests/oracles/nonlinear_cantilever.py``):
its first-mode frequency at mode coordinate a is omega_0 (1 + (3/8) alpha_c a^2 / beta^4 - alpha_i a^2 / 4), the first
term the curvature's, the second the axial inertia's. Each model's shift is measured against its own small-amplitude
run (a = 0.005, shifts 100 x smaller), so its discretisation error cancels."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from oracles import nonlinear_cantilever
from scipy.interpolate import CubicSpline

from comparisons.core.align import align
from comparisons.core.metrics import all_metrics
from scenarios.library import load

SMALL = 0.005  # mode coordinate of the small-amplitude run: its shifts are 1 % of those at 0.05


def tip_frequency_hz(trajectory, channel: str = "boom1_tip_v_m") -> float:
    """Mean frequency of ``channel`` from the least-squares slope of its upward zero crossings (linearly
    interpolated between output samples) against their count."""
    t = trajectory["t_s"].to_numpy()
    y = trajectory[channel].to_numpy()
    y = y - y.mean()
    i = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    crossings = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return 1.0 / np.polyfit(np.arange(len(crossings)), crossings, 1)[0]


def runs(name: str, q: float, second: float) -> tuple:
    """(reference, exudyn) trajectories of ``name`` with first-mode coordinates q on boom 1 and ``second`` x q on
    boom 2 (-1: mirror-symmetric, 1: antisymmetric, 0: one boom)."""
    pytest.importorskip("exudyn")
    import exudyn_model
    import reference_model

    sc = load(
        name,
        [
            f"booms.1.mode1_v_initial_fraction={q}",
            f"booms.2.mode1_v_initial_fraction={second * q}",
            "output.step_s=5.0",  # ~200 samples a period: the crossings interpolate to ~1e-6 of the period
        ],
    )
    return reference_model.simulate(sc), exudyn_model.simulate(sc)


def test_the_oracle_reproduces_the_published_first_mode_coefficients():
    """The oracle's Galerkin integrals of the first mode (unit mean square) are the published ones: alpha_c = 40.4407
    (curvature) and alpha_i = 4.5968 (inertia), as tabulated for the first mode by Nayfeh & Pai (2004) and used by
    Malatkar & Nayfeh (2003); to their 6 digits (its 64-point Gauss rules are exact to round-off here)."""
    alpha_c, alpha_i = nonlinear_cantilever.coefficients()
    assert alpha_c == pytest.approx(40.4407, abs=1e-4)
    assert alpha_i == pytest.approx(4.5968, abs=1e-4)


def test_the_symmetric_10_percent_tip_case_differs_by_the_curvature_nonlinearity():
    """``gg_tip_planar_symmetric`` (tips 10 % of L, mirror-symmetric: the hub holds still and each boom vibrates as a
    cantilever): one orbit, both models at their defaults.

    * the reference model's shift is the inertia term alone, -2.84e-3 (measured -2.95e-3: within 10 %, the gravity
      gradient's tension, 3 n^2 / omega_0^2 = 1.5 % of the stiffness, and the higher modes' share of the motion);
    * Exudyn's shift minus the reference's is the curvature term, 3.04e-3 (measured 3.02e-3: within 5 %);
    * the whole-history distance of the tips is that frequency difference's phase drift at the end of the run,
      2 sin(pi f df T) (predicted 0.275, measured 0.272: within 5 %), the 0.27 of the converged table, while at
      a = 0.005 (shifts 100 x smaller) the histories agree within the table's 0.02 (measured 2e-3)."""
    big, small = runs("gg_tip_planar_symmetric", 0.05, -1.0), runs("gg_tip_planar_symmetric", SMALL, -1.0)
    f = {(m, a): tip_frequency_hz(r[i]) for a, r in ((0.05, big), (SMALL, small)) for i, m in enumerate("re")}
    shift = {m: f[m, 0.05] / f[m, SMALL] - 1.0 for m in "re"}
    (c_big, i_big), (c_small, i_small) = (nonlinear_cantilever.frequency_shift(a) for a in (0.05, SMALL))
    curvature, inertia = c_big - c_small, i_big - i_small
    assert shift["r"] == pytest.approx(inertia, rel=0.10)
    assert shift["e"] - shift["r"] == pytest.approx(curvature, rel=0.05)

    def distance(pair) -> float:
        a, b = (r["boom1_tip_v_m"].to_numpy() for r in pair)
        return float(np.abs(a - b).max() / np.abs(a).max())

    duration = big[0]["t_s"].iloc[-1]
    drift = 2.0 * math.pi * f["r", 0.05] * (f["e", 0.05] / f["r", 0.05] - 1.0) * duration
    assert distance(big) == pytest.approx(2.0 * math.sin(drift / 2.0), rel=0.05)
    assert distance(small) < 0.02


def test_the_antisymmetric_tip_frequency_difference_grows_as_the_square_of_the_tip():
    """``gg_tip_planar_antisymmetric`` (tips 10 % of L in the same rotational sense: the hub pitches with them, so the
    mode is not the cantilever's and the oracle's coefficient does not apply). The cause is still the curvature
    nonlinearity: the models' frequency difference, less its small-amplitude part (Exudyn's 4 s step's period
    error, -4.6e-4, which finer steps remove), grows as a^2: from a = 0.025 to 0.05 by 4 (measured 4.09: within
    10 %), of the cantilever's size and sign (measured 4.06e-3 at 0.05 against its 3.07e-3: within a factor 1.5;
    Exudyn hardening against the reference model). Over the run's 40 periods that is the 0.87 tip distance.

    ``gg_tip_3d_antisymmetric`` is the same case at a = 0.01 (tips 2 % of L): its difference is the a^2 share of
    the one at 0.05 (within 15 %; measured 1.2e-4), whose phase drift over the 40 periods, 2 sin(pi f df T) =
    0.031, alone exceeds the 0.02 of the converged table: that table's 0.040 (Exudyn's own change 0.012 beside it)
    cannot be refined away."""
    f = {}
    for a in (0.05, 0.025, 0.01, SMALL):
        ref, exu = runs("gg_tip_planar_antisymmetric", a, 1.0)
        f[a] = tip_frequency_hz(exu) / tip_frequency_hz(ref) - 1.0
        if a == 0.01:
            f_ref, duration = tip_frequency_hz(ref), ref["t_s"].iloc[-1]
    grown = {a: f[a] - f[SMALL] for a in (0.05, 0.025, 0.01)}
    assert grown[0.05] / grown[0.025] == pytest.approx(4.0, rel=0.10)
    cantilever = nonlinear_cantilever.frequency_shift(0.05)[0]
    assert cantilever / 1.5 < grown[0.05] < 1.5 * cantilever
    share = (0.01**2 - SMALL**2) / (0.05**2 - SMALL**2)
    assert grown[0.01] == pytest.approx(share * grown[0.05], rel=0.15)
    drift = 2.0 * math.sin(math.pi * f_ref * share * grown[0.05] * duration)
    assert drift > 0.02


def test_the_displaced_spinning_boom_distance_grows_as_the_square_of_its_initial_tip():
    """``spin_deploy_boom1_displaced`` (boom 1's tip displaced 5 % of its 5 m at the start of a spinning deployment):
    boom 1's whole-history distance between the models, over the first 150 s (5 -> 20 m, 16 elements, 320 steps per
    bending period, 4 modes), at initial tips of 5, 2.5 and 1.25 % is c0 + c2 f^2: an amplitude-independent part
    (discretisation and any linear difference: normalized, it does not change with the tip) and one growing as the
    tip's square, the curvature nonlinearity's signature. Measured 0.0361, 0.0113, 0.0054: the fit through the first
    two (c0 = 0.0030) predicts the third within 10 % (0.0051), and the quadratic part is 90 % or more of the distance
    at 5 % (92 %); a part linear in f instead would predict a negative distance at 1.25 %. Over 900 s the 5 % and
    2.5 % distances are 0.045 and 0.011 (ratio 4.1) at the converged table's settings (32 elements, 320 steps)."""

    def distance(f: float) -> float:
        pytest.importorskip("exudyn")
        import exudyn_model
        import reference_model

        sc = load(
            "spin_deploy_boom1_displaced",
            [
                "exudyn.elements_per_boom=16",
                "exudyn.min_step_s=0.0025",
                "exudyn.steps_per_bending_period=320",
                "exudyn.steps_per_revolution=1000",
                "reference.modes_per_direction=4",
                f"booms.1.tip_v_initial_fraction={f}",
                "output.duration_s=150.0",
            ],
        )
        a, b = (m.simulate(sc)["boom1_tip_v_m"].to_numpy() for m in (reference_model, exudyn_model))
        return float(np.abs(a - b).max() / np.abs(a).max())

    d = {f: distance(f) for f in (0.05, 0.025, 0.0125)}
    c2 = (d[0.05] - d[0.025]) / (0.05**2 - 0.025**2)
    c0 = d[0.05] - c2 * 0.05**2
    assert c0 + c2 * 0.0125**2 == pytest.approx(d[0.0125], rel=0.10)
    assert c2 * 0.05**2 >= 0.9 * d[0.05]


#: ``gg_tip_planar_one_boom`` at the base settings of the suite paper-converged (16 elements, 1 s steps, 5 modes):
#: at Exudyn's defaults its period error (-3.9e-4 of the antisymmetric mode at 8 elements and 2 s steps, measured)
#: is as large as the curvature's share at a = 0.0125, and the small-amplitude distance 0.05 (0.02 at 16 elements
#: and 2 s steps), so that the distance's amplitude-independent part would hide the a^2 growth
ONE_BOOM_SETTINGS = [
    "exudyn.newton_absolute_tolerance=1e-8",
    "exudyn.elements_per_boom=16",
    "exudyn.step_s=1.0",
    "reference.modes_per_direction=5",
]
ONE_BOOM_CHANNELS = ("pitch_rad", "omega_z_radps", "boom1_tip_v_m", "boom2_tip_v_m")  # the converged table's failing


@pytest.fixture(scope="module")
def one_boom() -> dict:
    """a -> (scenario, reference, exudyn) of ``gg_tip_planar_one_boom`` with boom 1's first-mode coordinate a (tip
    2 a L) and boom 2 straight, over its whole orbit (the converged table's window: no excursion here)."""
    pytest.importorskip("exudyn")
    import exudyn_model
    import reference_model

    out = {}
    for a in (0.05, 0.025, SMALL):
        sc = load("gg_tip_planar_one_boom", [*ONE_BOOM_SETTINGS, f"booms.1.mode1_v_initial_fraction={a}"])
        out[a] = (sc, reference_model.simulate(sc), exudyn_model.simulate(sc))
    return out


def mirror_modes(trajectory) -> pd.DataFrame:
    """The two modes the mirror symmetry separates: "symmetric", (tip 1 - tip 2) / 2 (the booms as cantilevers, the
    hub still: the mode of ``gg_tip_planar_symmetric``), and "antisymmetric", (tip 1 + tip 2) / 2 (the hub pitching
    with them: ``gg_tip_planar_antisymmetric``'s). One boom's tip is half of each, so it beats between them."""
    t1, t2 = (trajectory[f"boom{i}_tip_v_m"].to_numpy() for i in (1, 2))
    return pd.DataFrame(
        {"t_s": trajectory["t_s"].to_numpy(), "symmetric": (t1 - t2) / 2, "antisymmetric": (t1 + t2) / 2}
    )


def metrics(sc, ref, exu) -> dict:
    """The converged table's per-channel metrics (``comparisons.core.metrics``) in the scenario's window."""
    crit = sc.criteria
    return all_metrics(align(ref, exu, math.radians(crit.large_excursion_angle_deg), crit.large_excursion_channels))


@pytest.mark.slow
def test_the_one_boom_tip_beats_two_modes_each_shifted_by_the_curvature_nonlinearity(one_boom):
    """``gg_tip_planar_one_boom`` (boom 1's tip 10 % of L, boom 2 straight): its tips beat between the symmetric and the
    antisymmetric mode, which the mirror symmetry separates exactly (:func:`mirror_modes`), so each mode's frequency
    is read off by its zero crossings as in the two cases above. Exudyn's frequency over the reference model's, less
    its value at a = 0.005 (the discretisation's part: 2.0e-5 and -1.0e-5), per mode:

    * grows as a^2: from a = 0.025 to 0.05 by 4 (measured 4.10 and 4.10: within 10 %, as for the antisymmetric case);
    * the symmetric mode's is the oracle's curvature term of two modes (Lindstedt-Poincare on each boom's cubic with
      the mode amplitudes S = A = a / 2: (3/8) (alpha_c / beta^4) (S^2 + 2 A^2), 3/4 of the one-mode term at a):
      2.28e-3 predicted, 2.42e-3 measured (within 10 %). Two thirds of it is the cross term 2 A^2, whose coefficient
      takes the antisymmetric mode's shape on each boom for the cantilever's; with that mode's own coefficient
      instead (1.32 x the cantilever's, the antisymmetric case's 4.06e-3 against 3.07e-3) it would be 21 % higher,
      so the measured 6 % is that approximation's, and 10 % bounds it;
    * the antisymmetric mode's is of the same size and sign (measured 2.76e-3, 1.21 x the symmetric prediction:
      within a factor 1.5, as for the antisymmetric case, whose mode the oracle does not describe)."""
    grown = {}
    for mode in ("symmetric", "antisymmetric"):
        rel = {
            a: tip_frequency_hz(mirror_modes(exu), mode) / tip_frequency_hz(mirror_modes(ref), mode) - 1.0
            for a, (_sc, ref, exu) in one_boom.items()
        }
        grown[mode] = {a: rel[a] - rel[SMALL] for a in (0.05, 0.025)}
        assert grown[mode][0.05] / grown[mode][0.025] == pytest.approx(4.0, rel=0.10)
    two_modes = 0.75 * (nonlinear_cantilever.frequency_shift(0.05)[0] - nonlinear_cantilever.frequency_shift(SMALL)[0])
    assert grown["symmetric"][0.05] == pytest.approx(two_modes, rel=0.10)
    assert two_modes / 1.5 < grown["antisymmetric"][0.05] < 1.5 * two_modes


@pytest.mark.slow
def test_the_one_boom_distances_are_the_two_modes_phase_drift_and_grow_as_the_square_of_the_tip(one_boom):
    """The converged table's distances of ``gg_tip_planar_one_boom`` (its 4 failing channels, 0.34-0.45 at 10 %) are
    the curvature nonlinearity's:

    * each tip's distance at a = 0.05 is the phase drift of the two modes' frequency differences: Exudyn's modes
      (:func:`mirror_modes`) replayed at the reference model's frequencies (time scaled by the ratio of their zero
      crossings' frequencies, cubic interpolation) are the reference's tips within 0.012 of their peak (asserted:
      within the table's 0.02, so without the drift these channels would pass), and the distance of that replay to
      Exudyn's tips is the measured one within 5 % (0.410 for 0.407, 0.446 for 0.442): the replay leaves out the
      amplitude and shape differences, that 0.012, 3 % of a 0.4 distance at most;
    * in a linear model every channel's largest difference is proportional to the initial tip, so D = max |e| / a is
      amplitude-independent, whatever the discretisation or linear modelling difference. Measured D = c0 + c2 a^2:
      the amplitude-independent part c0 is at most D(0.005), which is 1.0-1.1 % (tips), 1.6 % (pitch) and 4.6 % (pitch
      rate) of D(0.05) (asserted: at most 10 %, the quadratic share 90 % or more, as for the displaced spinning
      boom); and for the tips and the pitch c2 from a = 0.025 is c2 from a = 0.05 within 10 % (measured 0.1 %, 3 %
      and 6 %; a part linear in a would give 1.8 x, a quartic 0.26 x). The pitch rate's c2 from 0.025 is 18 % below
      the one from 0.05 (it grows faster than a^2 at the largest tip; not asserted): its spectrum at 0.05 has a line
      at 7.4 mHz, 2.5 x the antisymmetric mode's, that the smaller tips lack; not explained yet."""
    sc, ref, exu = one_boom[0.05]
    t = ref["t_s"].to_numpy()
    m_ref, m_exu = mirror_modes(ref), mirror_modes(exu)
    replayed = {}
    for mode in ("symmetric", "antisymmetric"):
        ratio = tip_frequency_hz(m_exu, mode) / tip_frequency_hz(m_ref, mode)
        replayed[mode] = CubicSpline(t, m_exu[mode].to_numpy())(t / ratio)  # t / ratio <= t: inside the record
    predicted_ref = {
        "boom1_tip_v_m": replayed["symmetric"] + replayed["antisymmetric"],
        "boom2_tip_v_m": replayed["antisymmetric"] - replayed["symmetric"],
    }
    measured = {a: metrics(*runs) for a, runs in one_boom.items()}
    for channel, p in predicted_ref.items():
        a, b = ref[channel].to_numpy(), exu[channel].to_numpy()
        assert np.abs(p - a).max() / np.abs(a).max() < 0.02
        assert np.abs(b - p).max() / np.abs(a).max() == pytest.approx(measured[0.05][channel].normalized, rel=0.05)

    for channel in ONE_BOOM_CHANNELS:
        D = {a: measured[a][channel].max_abs / a for a in measured}
        assert D[SMALL] <= 0.10 * D[0.05]
        if channel != "omega_z_radps":
            c2 = {a: (D[a] - D[SMALL]) / (a**2 - SMALL**2) for a in (0.05, 0.025)}
            assert c2[0.025] == pytest.approx(c2[0.05], rel=0.10)
