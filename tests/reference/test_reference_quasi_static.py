"""The quasi-static booms (``[reference] quasi_static_booms = true``, docs/reference-model.md 5.4): the booms' modal
coordinates slaved to the static balance of their elastic rows, only ``[q, omega]`` integrated.

What is checked: the static deflection against the closed form of a uniform cantilever under the Coriolis load of
its deployment and the Euler load of the hub's de-spin; the de-spin law and H; agreement with the full model on the
stiff library case, within the vibration the full model carries and the reduction leaves out; the refusals (booms
not stiff enough, configurations not supported); the default (off).
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles.despin_law import spin_law_deviation  # tests/ is on sys.path (conftest)

import scenarios
from reference_model import ReferenceModelError, check_scenario, parse_options, quasi_static, simulate
from scenarios.tables import ScenarioError

QS = "reference.quasi_static_booms=true"
STIFF = "analytic_spin_deploy_stiff"


@pytest.mark.parametrize("hub_inertia", [1e9, 18.0])
def test_static_deflection_is_the_cantilever_under_coriolis_and_euler_loads(hub_inertia):
    """At t = 0 (L = 5 m, U = 0.1 m/s, spin 0.1 rad/s, EI = 1e4 N m^2) each boom's static lag deflection is that of
    a uniform cantilever under the Coriolis load of its deployment, q = 2 rho omega U per unit length
    (tip -q L^4 / (8 EI)), and the Euler load of the hub's de-spin, rho |omega'| s (tip +11 rho |omega'| L^5 /
    (120 EI)), omega' = -omega (dI/dt) / I from the de-spin law with I = I_hub + sum rho L^3 / 3 and dI/dt = sum
    rho L^2 U: closed forms independent of the model. A hub of 1e9 kg m^2 leaves the Coriolis load alone, the
    library's 18 kg m^2 both (the Euler load is 19 % of the Coriolis one). Out of the plane nothing bends.
    Tolerance 2e-4 relative: 4 eigenmodes represent the two loads' tip deflections to 6e-5 (the series' tail,
    sum 4 sigma_k / beta_k^5 beyond k = 4; measured 4.2e-5 and 5.1e-5; 2 modes: 9e-4 and 1.1e-3); the spin's net
    stiffening 0.19 (omega / omega_1)^2 = 2e-7 and the inertia of the convected shape ((U / L) / omega_1)^2 = 5e-8
    are below it."""
    sc = scenarios.load(
        STIFF,
        [QS, "output.duration_s=2", "reference.modes_per_direction=4",
         f"hub.inertia_kgm2=[{hub_inertia},{hub_inertia},{hub_inertia}]"],
    )  # fmt: skip
    df = simulate(sc)
    w = df.omega_z_radps.iloc[0]
    I_z = hub_inertia + sum(b.density_kgpm * b.length_start_m**3 / 3 for b in sc.booms)
    dI = sum(b.density_kgpm * b.length_start_m**2 * b.profile.rate_at(0.0) for b in sc.booms)
    wdot = -w * dI / I_z
    for i, b in enumerate(sc.booms, start=1):
        rho, L, U, EI = b.density_kgpm, b.length_start_m, b.profile.rate_at(0.0), b.bending_stiffness_v_Nm2
        tip = -2 * rho * w * U * L**4 / (8 * EI) + 11 * rho * abs(wdot) * L**5 / (120 * EI)
        assert df[f"boom{i}_tip_v_m"].iloc[0] == pytest.approx(tip, rel=2e-4)
        assert df[f"boom{i}_tip_w_m"].abs().max() <= 1e-12 * abs(tip)


def test_agrees_with_the_full_model_on_the_stiff_spinning_deployment():
    """``analytic_spin_deploy_stiff`` over its first 49 s (four 1e4 N m^2 booms deploying 5 -> 9.9 m, no stop yet):

    * the reduction meets the de-spin law I_z(t) omega_z(t) = H_0 and conserves H to 1e-5: the modal rates it drops
      carry at most rho L^2 |da/dt| ~ 1e-6 of H_0 here (tips ~1e-5 m growing as L^4 at 0.1 m/s), the deflected
      booms' inertia (tip / L)^2 ~ 1e-12; measured 3.0e-8 (law) and 3.4e-8 (H) here, 2.8e-7 and 2.9e-7 over the
      whole 1370 s run, 10x less with EI = 1e5 (the dropped rates scale as the deflection, 1 / EI);
    * the full model rings: it starts straight, so the static deflection of the start, |tip_qs(0)| = 2.9e-6 m, is
      the amplitude of its free vibration about the balance, undamped; that amplitude grows as the booms lengthen
      (measured 1.76 |tip_qs(0)| by 49 s, of which sqrt(L / L0) = 1.4 is the first mode's adiabatic invariant,
      modal mass rho L and frequency ~ 1 / L^2; the rest is not analysed here): the tips agree to 2.5 |tip_qs(0)|.
      The vibration carries angular momentum (the full model's own deviation from the de-spin law, 2.6e-4 here), so
      omega_z agrees to twice the two models' deviations from the law (measured 2.6e-4 against the bound 5.3e-4);
    * the attitude (pitch) to 1e-6 of its peak (measured 1.3e-7): it integrates omega_z."""
    overrides = ["output.duration_s=49", "output.step_s=0.5"]
    sc = scenarios.load(STIFF, overrides)
    full = simulate(sc)
    qs = simulate(scenarios.load(STIFF, [*overrides, QS]))
    law_full, law_qs = spin_law_deviation(full, sc), spin_law_deviation(qs, sc)
    assert law_qs <= 1e-5
    H = qs[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert np.abs(H - H[0]).max() <= 1e-5 * np.linalg.norm(H[0])
    w_full, w_qs = full.omega_z_radps.to_numpy(), qs.omega_z_radps.to_numpy()
    assert np.abs(w_qs / w_full - 1).max() <= 2 * (law_full + law_qs)
    assert np.abs(qs.pitch_rad - full.pitch_rad).max() <= 1e-6 * np.abs(full.pitch_rad).max()
    for i in range(1, 5):
        tip0 = abs(qs[f"boom{i}_tip_v_m"].iloc[0])
        assert tip0 > 1e-6, "the booms must bend"
        assert np.abs(qs[f"boom{i}_tip_v_m"] - full[f"boom{i}_tip_v_m"]).max() <= 2.5 * tip0


def test_refuses_booms_not_stiff_enough():
    """EI = 1 N m^2 on the 5 m booms spinning at 0.1 rad/s: the first bending frequency 0.93 rad/s is not far above
    the forcing (2 |omega| = 0.2 rad/s, (omega_f / omega_1)^2 = 0.047 above the reduction's bound 1e-2): the run
    fails at t = 0 with ReferenceModelError naming the option and the boom, not a silent wrong answer."""
    sc = scenarios.load(STIFF, [QS, "booms.*.bending_stiffness_Nm2=1"])
    with pytest.raises(ReferenceModelError, match=r"reference\.quasi_static_booms: boom 1 .* not stiff enough") as e:
        simulate(sc)
    assert e.value.t_s == 0.0


def test_fixed_point_that_does_not_contract_fails(monkeypatch):
    """The fixed point's own test, behind the frequency bound (lifted here): without foreshortening the spin softens
    the lag plane by Omega^2, so the iteration on the bending stiffness alone contracts by Omega^2 / omega_1^2, 0.78
    for EI = 0.015 N m^2 on the 5 m booms at 0.1 rad/s (omega_1 = 0.11 rad/s): above MAX_CONTRACTION = 0.5 it fails
    naming the option, at t = 0."""
    monkeypatch.setattr(quasi_static, "MAX_FREQUENCY_RATIO2", np.inf)
    sc = scenarios.load(STIFF, [QS, "booms.*.bending_stiffness_Nm2=0.015", "reference.foreshortening=false"])
    with pytest.raises(ReferenceModelError, match=r"reference\.quasi_static_booms: the booms' static balance does not"):
        simulate(sc)


@pytest.mark.parametrize(
    "name,overrides,key",
    [
        (STIFF, ["booms.1.tip_v_initial_fraction=0.001"], r"booms\[1\]\.tip_v/w_initial_fraction"),
        (STIFF, ["booms.2.tip_mass_kg=0.5"], r"booms\[2\]\.tip_mass_kg"),
        (STIFF, ["reference.method=radau5"], r"reference\.method"),
        ("literature_kane_spinup", [], r"reference\.quasi_static_booms: a driven hub"),
    ],
)
def test_refuses_unsupported_configurations_naming_the_key(name, overrides, key):
    """What the reduction does not handle is refused before it runs (``check_scenario``: a ScenarioError, the CLI's
    exit 2) and by ``simulate`` itself, naming the key: initial deflections (a free vibration), tip bodies, the
    compiled integrators (they integrate the full state), a driven hub."""
    sc = scenarios.load(name, [*overrides, QS])
    with pytest.raises(ScenarioError, match=key):
        check_scenario(sc)
    with pytest.raises(ScenarioError, match=key):
        simulate(sc)


def test_off_by_default_and_validated():
    """The option is false unless a scenario sets it (no library scenario does) and takes booleans only."""
    assert parse_options({}).quasi_static_booms is False
    for sc in scenarios.list_library():
        assert sc.model_table("reference").get("quasi_static_booms", False) is False, sc.name
    with pytest.raises(ScenarioError, match=r"reference\.quasi_static_booms"):
        parse_options({"quasi_static_booms": 1})


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1, "true", "yes", [True], {"on": True}, None])
def test_a_hostile_value_is_refused_by_name(value):
    """Not a boolean (NaN, inf, a negative number, a string that reads like one, a list, a table, None): refused
    with the key named (ScenarioError, the CLI's exit 2), never taken as truthy."""
    with pytest.raises(ScenarioError, match=r"reference\.quasi_static_booms"):
        parse_options({"quasi_static_booms": value})


def test_a_cached_full_run_is_not_believed_for_a_reduced_one(tmp_path):
    """The option is part of the model's identity (its parsed options), so a trajectory cached for the full model is
    not reused for the reduced one, nor the other way round (the cache key differs; the entry stored for one is not
    found for the other)."""
    from comparisons.cache import cache_key, cached_trajectory, model_identity, store

    full = scenarios.load(STIFF, ["output.duration_s=5"])
    reduced = scenarios.load(STIFF, ["output.duration_s=5", QS])
    id_full, id_reduced = model_identity("reference", full), model_identity("reference", reduced)
    assert id_full["options"] != id_reduced["options"]
    assert cache_key("reference", full, id_full) != cache_key("reference", reduced, id_reduced)
    store("reference", full, tmp_path, simulate(full), id_full)
    assert cached_trajectory("reference", full, tmp_path, id_full) is not None
    assert cached_trajectory("reference", reduced, tmp_path, id_reduced) is None
