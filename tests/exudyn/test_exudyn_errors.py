"""Bad input and solver failure in the Exudyn model give clear errors."""

from __future__ import annotations

import pytest

pytest.importorskip("exudyn")

import scenarios  # noqa: E402
from exudyn_model import ExudynModelError, simulate  # noqa: E402
from scenarios.schema import ScenarioError  # noqa: E402

pytestmark = pytest.mark.exudyn


def test_newton_failure_names_the_time():
    """A step far beyond what the step rule allows (one 50 s step per spin revolution and per bending period of a
    spinning deployment at 2 rad/s: 16 rad of hub rotation in one step) leaves Newton without convergence: the
    model must fail loudly, naming the time, with ``t_s`` and the rows computed before it (docs/trajectory.md,
    "Model failures")."""
    sc = scenarios.load(
        "spin_deploy_flexible",
        overrides=[
            "output.duration_s=400.0",
            "output.step_s=50.0",
            "initial.pitch_rate_radps=2.0",
            "exudyn.steps_per_revolution=1",
            "exudyn.steps_per_bending_period=1",
            "exudyn.step_s=50.0",
            "exudyn.min_step_s=50.0",
        ],
    )
    with pytest.raises(ExudynModelError, match=r"Newton failure at t = \d") as info:
        simulate(sc)
    err = info.value
    assert isinstance(err.t_s, float) and 0.0 < err.t_s <= 400.0
    assert f"at t = {err.t_s:.6g} s" in str(err)
    # the pre-step function records t = 0 before the first step, so some row exists
    assert err.partial is not None and err.partial.t_s.iloc[-1] < err.t_s
    assert err.partial.attrs["model"] == "exudyn"


def test_unreachable_newton_tolerance_is_raised_to_the_residual_floor():
    """A Newton tolerance below round-off (1e-16 N, under the floor ~3e-15 EA of the cable's axial force) is not
    taken as asked, which would fail every step: the model uses 1e-14 EA (EA = 1e5 N here: 1e-9 N; exudyn_model.
    plan.newton_absolute_tolerance), reports it, and runs."""
    sc = scenarios.load(
        "gg_pitch_impulse_fixed_flexible",
        ["output.duration_s=100.0", "exudyn.newton_absolute_tolerance=1e-16", "exudyn.newton_relative_tolerance=1e-16"],
    )
    df = simulate(sc)
    settings = df.attrs["model_settings"]
    assert settings["newton_residual_force_scale_N"] == pytest.approx(1e5)
    assert settings["newton_absolute_tolerance_used"] == pytest.approx(1e-9)
    assert df.t_s.iloc[-1] == pytest.approx(100.0)


def test_the_axial_floor_grows_with_the_elements_only_above_the_default():
    """The tolerance's axial term is EA (n / 8)^1.5 above 8 elements per boom on one or two flexible booms (the floor
    measured there: in (2e-8, 4e-8] N at 128 elements for EA = 1e5 N, docs/exudyn-model.md), times the margin
    min(n / 8, 3 sqrt(N / 2)) on N > 2 booms, and EA itself up to 8, so that every run at the default 8 elements or
    fewer, and every two-boom run at any count, uses the tolerance it used before (compared exactly, for the
    library's EA = 1e5 and 1e7 N cases; two booms at 16, 32 and 128 elements against the formula before)."""
    from exudyn_model.options import options_of
    from exudyn_model.plan import ExudynPlan

    def tolerance(sc):
        plan = ExudynPlan.of(sc, options_of(sc))
        return plan.newton_absolute_tolerance_N, plan.newton_force_scale_N, plan.EA

    for name in ("gg_pitch_impulse_fixed_flexible", "literature_kane_spinup"):
        for n in (1, 4, 8):
            tol, F, EA = tolerance(scenarios.load(name, [f"exudyn.elements_per_boom={n}"]))
            assert F >= max(EA.values()) and tol == max(1e-8, 1e-14 * F)
            assert F == tolerance(scenarios.load(name))[1]
    for n in (16, 32, 128):  # two booms: the formula before, exactly
        tol, F, _ = tolerance(scenarios.load("gg_pitch_impulse_fixed_flexible", [f"exudyn.elements_per_boom={n}"]))
        assert F == 1e5 * (n / 8) ** 1.5 and tol == max(1e-8, 1e-14 * F)
    assert tol == pytest.approx(6.4e-8) and tol > 4e-8


def test_the_newton_tolerance_clears_the_floor_of_many_elements_on_four_booms():
    """The absolute Newton tolerance of ``spin_deploy_boom1_displaced`` with 32 elements per boom (the finest
    setting of the converged suite, ``docs/paper-converged.md``) is at least twice the largest round-off floor
    measured on that run, and every library scenario at its own settings (8 elements or fewer) keeps the tolerance
    and force scale of the formula before (``EA`` or ``J omega^2``, compared exactly).

    The floor: the residual after Newton's second iteration (the first takes it from ~1e-2 N to ~2e-8 N with a
    contraction of ~1e-6, so without round-off the second would end near 1e-14 N), over 300-1007 s of the 2.5 %
    initial tip at 320 steps per bending period (28000 steps; the same at 640): median 6e-9 to 9.5e-9 N per 100 s,
    largest 1.4e-8 N. The tolerance before was the configured 1e-8 N, inside that range: the step at t = 1007 s
    stalled at 1.0e-8 to 1.2e-8 N for 25 iterations and the run failed (a Newton failure at t = 1007.28 s; the
    measurement: docs/exudyn-model.md, "Tolerances"). Now 3.2e-8 N."""
    import numpy as np

    from exudyn_model.hub import deployment_at, hub_mass_properties
    from exudyn_model.initial import initial_omega_B
    from exudyn_model.options import options_of
    from exudyn_model.plan import ExudynPlan

    sc = scenarios.load("spin_deploy_boom1_displaced", ["exudyn.elements_per_boom=32"])
    plan = ExudynPlan.of(sc, options_of(sc))
    assert plan.newton_absolute_tolerance_N >= 2.0 * 1.4e-8
    for sc in scenarios.list_library():
        opt = options_of(sc)
        if opt.element != "cable" or opt.elements_per_boom > 8:
            continue
        try:
            plan = ExudynPlan.of(sc, opt)
        except ExudynModelError:  # a scenario the cable refuses (anisotropic bending)
            continue
        J = float(np.linalg.eigvalsh(hub_mass_properties(sc, deployment_at(sc, 0.0)).inertia_ref_B).max())
        w = float(np.linalg.norm(initial_omega_B(sc)))
        F = max(J * w * w, max(plan.EA.values(), default=0.0))
        assert plan.newton_force_scale_N == F, sc.name
        assert plan.newton_absolute_tolerance_N == max(opt.newton_absolute_tolerance, 1e-14 * F), sc.name


def test_anisotropic_bending_is_rejected():
    """Exudyn's cable has one bending stiffness: EI_v != EI_w is refused with the key in the message."""
    sc = scenarios.load(
        "gg_pitch_impulse_fixed_flexible",
        overrides=[
            "output.duration_s=100.0",
            "booms.1.bending_stiffness_v_Nm2=7.85",
            "booms.1.bending_stiffness_w_Nm2=9.0",
        ],
    )
    with pytest.raises(ExudynModelError, match=r"booms\[1\]\.bending_stiffness_v_Nm2") as info:
        simulate(sc)
    assert info.value.t_s is None and info.value.partial is None  # refused before t = 0


def test_exudyn_options_validated():
    """The model validates its own [exudyn] table (exudyn_model.options.parse_options; the message names the key),
    and the comparisons refuse the run before it starts (exit 2, tests/comparisons/test_cli_inputs.py)."""
    from exudyn_model.options import options_of

    for override, key in (
        ("exudyn.spectral_radius=1.5", "exudyn.spectral_radius"),
        ("exudyn.min_step_s=10.0", "exudyn.min_step_s"),
        ('exudyn.linear_solver="Pardiso"', "exudyn.linear_solver"),
        ("exudyn.colour=3", "exudyn.colour"),
        ("exudyn.modified_newton=1", "exudyn.modified_newton"),  # a number is not a boolean
        ('exudyn.modified_newton="yes"', "exudyn.modified_newton"),
        ("exudyn.modified_newton=nan", "exudyn.modified_newton"),
        ("exudyn.newton_contractivity=0.0", "exudyn.newton_contractivity"),  # below its range [1e-3, 1]
        ("exudyn.newton_contractivity=1.5", "exudyn.newton_contractivity"),
    ):
        with pytest.raises(ScenarioError, match=key):
            options_of(scenarios.load("gg_pitch_impulse_fixed_flexible", overrides=[override]))
