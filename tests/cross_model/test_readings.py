"""The readings of the paper as scenario keys (attitude convention, first-mode tip coordinate), honoured by both
models, and the readings study's bookkeeping (docs/paper-reproduction.md, "Readings of the paper")."""

from __future__ import annotations

import math

import numpy as np
import pytest

import scenarios
from comparisons.core.motion import classify
from comparisons.studies.paper.claims import CLAIMS
from comparisons.studies.paper.readings import (
    ATTITUDE_READINGS,
    HUB_READINGS,
    MEANING_PAIRS,
    MEANINGS,
    PAPER_GG_HUB,
    claims_for_meaning,
    reading_variant,
    readings_markdown,
)
from reference_model import simulate as ref_simulate
from reference_model.initial import initial_state as ref_initial_state
from reference_model.model import ReferenceModel
from reference_model.options import options_of
from scenarios import ScenarioError
from scenarios.frames import CONVENTIONS, angles_from_dcm, dcm_body_from_orbital
from scenarios.shapes import FIRST_MODE_TIP_UNIT_L2, first_mode_shape, first_mode_shape_unit_l2

ALONG_TRACK = 'attitude.convention="roll_y0_yaw_x_pitch_z"'


def test_unit_mean_square_first_mode():
    """The first cantilever eigenfunction normalised to int_0^1 phi^2 = 1 has phi(1) = 2 (a known property of every
    clamped-free eigenfunction): 64-point Gauss quadrature, round-off 1e-12; it is the tip-normalised shape x 2."""
    assert FIRST_MODE_TIP_UNIT_L2 == pytest.approx(2.0, abs=1e-12)
    x, w = np.polynomial.legendre.leggauss(64)
    phi, _ = first_mode_shape_unit_l2(0.5 * (x + 1.0))
    assert 0.5 * np.sum(w * phi * phi) == pytest.approx(1.0, abs=1e-12)
    xi = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(first_mode_shape_unit_l2(xi)[0], FIRST_MODE_TIP_UNIT_L2 * first_mode_shape(xi)[0])


def test_mode_coordinate_key_sets_twice_the_tip_fraction():
    """mode1_v_initial_fraction = q is the tip fraction 2 q (scenarios.shapes), in the library's Fig. 7 case and by
    override on the literal one; a file giving both keys nonzero is refused (an override of one drops the other),
    an unknown convention is refused naming the key, and a scenario without [attitude] has the default
    convention (exact)."""
    lib = scenarios.load("gg_tip_planar_one_boom")
    assert lib.booms[0].mode1_v_initial_fraction == 0.05 and lib.booms[0].tip_v_initial_fraction == pytest.approx(0.1)
    literal = "gg_tip_planar_antisymmetric_literal"
    sc = scenarios.load(literal, ["booms.1.tip_v_initial_fraction=0.0", "booms.1.mode1_v_initial_fraction=0.05"])
    assert sc.booms[0].tip_v_initial_fraction == pytest.approx(0.1, rel=1e-12)
    assert sc.booms[0].mode1_v_initial_fraction == 0.05 and sc.booms[1].mode1_v_initial_fraction is None
    assert sc.booms[1].tip_v_initial_fraction == 0.05
    assert sc.attitude.convention == "roll_x0_yaw_y_pitch_z" and lib.attitude.convention == "roll_y0_yaw_x_pitch_z"
    # an override of one of the two exclusive keys drops the other (scenarios.library.EXCLUSIVE_KEYS) ...
    over = scenarios.load(literal, ["booms.1.mode1_v_initial_fraction=0.05"])
    assert over.booms[0].tip_v_initial_fraction == pytest.approx(0.1, rel=1e-12)
    # ... while a file that gives both is refused
    raw = scenarios.read_toml(scenarios.library_paths()[literal])
    raw["booms"][0]["mode1_v_initial_fraction"] = 0.05
    with pytest.raises(ScenarioError, match=r"booms\[1\]\.mode1_v_initial_fraction: give either"):
        scenarios.Scenario.from_dict(raw)
    with pytest.raises(ScenarioError, match=r"attitude\.convention: must be one of"):
        scenarios.load(literal, ['attitude.convention="roll_z"'])
    with pytest.raises(ScenarioError, match=r"mode1_w_initial_fraction: 0.2 is outside"):
        scenarios.load(literal, ["booms.1.mode1_w_initial_fraction=0.2"])
    with pytest.raises(ScenarioError, match=r"initial\.roll_deg: 95 deg is beyond"):
        scenarios.load(literal, ['attitude.convention="yaw_x0_roll_y_pitch_z"', "initial.roll_deg=95.0"])


def test_both_models_start_from_the_same_tip_deflection_for_the_mode_key():
    """For mode1_v_initial_fraction = 0.05 on a 100 m boom both models start with the tip 2 x 0.05 x 100 = 10 m off
    the boom line: the reference model's first modal coordinate is the shape itself (projection exact to round-off), the
    Exudyn mesh places its nodes on the shape (arc length kept). Tolerance 1e-9 m, round-off."""
    pytest.importorskip("exudyn")
    from exudyn_model.initial import initial_state as exu_initial_state
    from exudyn_model.options import options_of as exudyn_options
    from reference_model.options import options_of as reference_options

    sc = scenarios.load(
        "gg_tip_planar_antisymmetric", ["booms.*.tip_v_initial_fraction=0.0", "booms.*.mode1_v_initial_fraction=0.05"]
    )
    model = ReferenceModel(sc, reference_options(sc))
    y = ref_initial_state(model)
    ref_tips = [float(model.basis.tip @ y[7 + b.q_slice.start : 7 + b.q_slice.start + b.n]) for b in model.booms]
    state = exu_initial_state(sc, exudyn_options(sc).elements_per_boom)
    exu_tips = []
    for mesh in state.meshes:
        spec = sc.booms[mesh.index]
        rel = (mesh.q[-1, :3] - state.hub.r_BN_N) @ state.hub.C_NB - np.array(spec.attach_m)
        exu_tips.append(float(rel @ spec.axes_B[1]))
    np.testing.assert_allclose(ref_tips, [10.0, 10.0], atol=1e-9)
    np.testing.assert_allclose(exu_tips, [10.0, 10.0], atol=1e-9)


def test_both_models_agree_at_a_non_default_convention_and_mode_key():
    """Exudyn honours the keys: a roll impulse about the along-track axis (roll_y0_yaw_x_pitch_z) and a 5 % first-mode
    coordinate (tip 10 % of L), 300 s each. The initial inertial rates agree exactly; the histories agree as in the
    library cases: roll within 1e-5 of its peak (measured 1e-6), and for the large tip displacement pitch within 2 %
    and the tips within 3 % of their peaks (measured 0.8 % and 1.6 %: the ANCF cable's exact curvature against the
    linear bending of the reference model, a frequency shift ~ (tip/L)^2, plus Exudyn's step)."""
    pytest.importorskip("exudyn")
    import exudyn_model
    from exudyn_model.initial import initial_omega_B

    roll = scenarios.load("gg_roll_impulse_fixed_rigid", [ALONG_TRACK, "output.duration_s=300.0"])
    model = ReferenceModel(roll, options_of(roll))
    np.testing.assert_allclose(initial_omega_B(roll), ref_initial_state(model)[4:7], rtol=1e-14, atol=1e-18)
    a, b = ref_simulate(roll), exudyn_model.simulate(roll)
    peak = np.abs(a.roll_rad).max()
    assert peak > 0.1  # the roll is about y0: a large angle, not the library's roll
    for ch in ("roll_rad", "yaw_rad", "pitch_rad"):
        assert np.abs(a[ch] - b[ch]).max() < 1e-5 * peak, ch
    tip = scenarios.load(
        "gg_tip_planar_antisymmetric",
        ["booms.*.tip_v_initial_fraction=0.0", "booms.*.mode1_v_initial_fraction=0.05", "output.duration_s=300.0"],
    )
    a, b = ref_simulate(tip), exudyn_model.simulate(tip)
    assert np.abs(b.pitch_rad).max() == pytest.approx(np.abs(a.pitch_rad).max(), rel=0.02)
    for ch in ("boom1_tip_v_m", "boom2_tip_v_m"):
        assert np.abs(a[ch] - b[ch]).max() < 0.03 * np.abs(a[ch]).max(), ch


def test_a_convention_only_renames_the_same_motion():
    """The same physical roll impulse about y0, given as roll' in roll_y0_yaw_x_pitch_z and as yaw' in the library
    convention (its yaw turns about the displaced y, y0 at zero attitude), is the same motion: the inertial rates
    agree to round-off, and the attitude matrices rebuilt from each run's angles in its own convention agree
    (1e-9: the integrator's tolerance on identical equations). The trajectory's roll column is the convention's."""
    common = ["output.duration_s=600.0", "output.step_s=20.0"]
    a = ref_simulate(scenarios.load("gg_roll_impulse_fixed_rigid", [ALONG_TRACK, *common]))
    b = ref_simulate(
        scenarios.load(
            "gg_roll_impulse_fixed_rigid",
            ['attitude.convention="roll_x0_yaw_y_pitch_z"', "initial.roll_rate_thetadot=0.0"]
            + ["initial.yaw_rate_thetadot=1.0", *common],
        )
    )
    cols = ["omega_x_radps", "omega_y_radps", "omega_z_radps"]
    np.testing.assert_allclose(a[cols].to_numpy(), b[cols].to_numpy(), atol=1e-12)
    Ca = np.stack(
        [dcm_body_from_orbital(*r, "roll_y0_yaw_x_pitch_z") for r in a[["roll_rad", "yaw_rad", "pitch_rad"]].to_numpy()]
    )
    Cb = np.stack([dcm_body_from_orbital(*r) for r in b[["roll_rad", "yaw_rad", "pitch_rad"]].to_numpy()])
    np.testing.assert_allclose(Ca, Cb, atol=1e-9)
    assert np.abs(a.roll_rad).max() > 0.2  # about y0: the roll column of this convention carries the impulse


def test_motion_classifier_reads_the_scenario_convention():
    """comparisons.core.motion rebuilds C_BO in the scenario's convention: the same motion named in two conventions
    gets the same tumbling verdict and the same attitude-matrix evidence (tilt of the orbit normal, 1e-9 deg)."""
    sc = scenarios.load("gg_roll_impulse_fixed_rigid", [ALONG_TRACK, "output.duration_s=600.0"])
    df = ref_simulate(sc)
    m = classify(df, sc)
    roll, yaw, pitch = angles_from_dcm(
        np.stack(
            [
                dcm_body_from_orbital(*r, sc.attitude.convention)
                for r in df[["roll_rad", "yaw_rad", "pitch_rad"]].to_numpy()
            ]
        )
    )
    renamed = df.copy()
    renamed["roll_rad"], renamed["yaw_rad"], renamed["pitch_rad"] = roll, yaw, pitch
    lib = scenarios.load(
        "gg_roll_impulse_fixed_rigid", ['attitude.convention="roll_x0_yaw_y_pitch_z"', "output.duration_s=600.0"]
    )
    m2 = classify(renamed, lib)
    assert m.kind == m2.kind
    assert m.evidence["max_normal_tilt_deg"] == pytest.approx(m2.evidence["max_normal_tilt_deg"], abs=1e-9)


def test_reading_variants_change_only_what_they_read():
    """reading_variant: the library's readings (roll about the along-track axis, I22 = 18 about the boom axis, the
    mode coordinate) give None (the library run is shared); the convention is written only for scenarios with an
    initial roll or yaw; the hub reading only swaps the paper's gravity-gradient hub; the tip reading moves each
    nonzero gravity-gradient deflection between tip_*_initial_fraction and mode1_*_initial_fraction with the same
    number, and leaves Fig. 10's 0.25 m (given in metres) alone."""
    library = ("roll_y0_yaw_x_pitch_z", "x", "q")
    for name in ("gg_roll_impulse_fixed_rigid", "gg_tip_3d_one_boom", "spin_deploy_boom1_displaced"):
        assert reading_variant(name, *library) is None
    assert reading_variant("gg_pitch_impulse_fixed_rigid", "roll_x0_yaw_y_pitch_z", "x", "q") is None
    raw = reading_variant("gg_roll_impulse_fixed_rigid", "roll_x0_yaw_y_pitch_z", "y", "q")
    assert "attitude" not in raw  # the default convention
    assert raw["hub"]["inertia_kgm2"] == PAPER_GG_HUB == HUB_READINGS["y"][1]
    assert reading_variant("spin_deploy_flexible", "roll_y0_yaw_x_pitch_z", "y", "f") is None  # isotropic hub
    raw = reading_variant("gg_tip_3d_one_boom", "roll_y0_yaw_x_pitch_z", "x", "f")
    assert raw["booms"][0]["tip_v_initial_fraction"] == 0.01 and "mode1_v_initial_fraction" not in raw["booms"][0]
    assert scenarios.Scenario.from_dict(raw).booms[0].tip_v_initial_fraction == 0.01
    assert scenarios.load("gg_tip_3d_one_boom").booms[0].tip_v_initial_fraction == pytest.approx(0.02)
    assert set(ATTITUDE_READINGS) == set(CONVENTIONS)


def test_meanings_select_one_claim_of_each_pair():
    """Each meaning of "unstable" counts one claim of every (excursion, tumbling) pair and every other claim."""
    ids = [c.id for c in CLAIMS]
    for meaning in MEANINGS:
        chosen = claims_for_meaning(meaning)
        assert len(chosen) == len(ids) - len(MEANING_PAIRS)
        for e, t in MEANING_PAIRS:
            assert (e in chosen) != (t in chosen)
    assert "4t" in claims_for_meaning("tumbling") and "4" in claims_for_meaning("large excursion")


def test_readings_markdown_layout():
    """The generated readings table: a legend, one count row per combination, one row per claim."""
    claims = {c.id: {"value": 1.0 if c.id != "8a" else math.inf, "verdict": "confirmed"} for c in CLAIMS}
    study = {"model": "reference", "combinations": [
        {"convention": "roll_x0_yaw_y_pitch_z", "hub": "y", "tip": "f", "claims": claims},
        {"convention": "roll_y0_yaw_x_pitch_z", "hub": "x", "tip": "q", "claims": claims},
    ]}  # fmt: skip
    text = readings_markdown(study)
    assert "| V-y-f |" in text and "| T1-x-q |" in text
    n = len(CLAIMS) - len(MEANING_PAIRS)
    assert f"{n} / {n}" in text
    assert sum(1 for line in text.splitlines() if line.startswith("| ") and "(Fig." in line) == len(CLAIMS)
    assert "never yes" in text


def test_readings_flag_writes_the_table_without_a_stored_run(tmp_path, monkeypatch):
    """`xval paper RUN_DIR --readings --doc FILE` runs the study (stubbed here: the real one is ~80 reference runs)
    and replaces the table between its markers; no validate run is needed in RUN_DIR."""
    import comparisons.studies.paper.readings as readings
    from comparisons.cli import main

    claims = {c.id: {"value": 2.0, "verdict": "contradicted"} for c in CLAIMS}
    combo = {"convention": "roll_y0_yaw_x_pitch_z", "hub": "x", "tip": "q", "library": True, "claims": claims}
    study = {"model": "reference", "combinations": [combo]}
    seen = {}
    monkeypatch.setattr(readings, "readings_study", lambda cache: seen.setdefault("cache", cache) and study)
    monkeypatch.setattr(
        readings, "readings_jobs", lambda: []
    )  # nothing to run ahead on Dask (tests/comparisons/test_prefetch.py)
    doc = tmp_path / "doc.md"
    doc.write_text(f"before\n{readings.READINGS_BEGIN}\nold\n{readings.READINGS_END}\nafter\n")
    run = tmp_path / "run"
    run.mkdir()
    assert main(["paper", str(run), "--readings", "--doc", str(doc)]) == 0
    text = doc.read_text()
    assert "old" not in text and "**T1-x-q** (library)" in text and text.endswith("after\n")
    assert seen["cache"] == run / "cache" and (run / "paper" / "readings.md").exists()
