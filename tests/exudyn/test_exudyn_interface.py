"""The Exudyn model's entry points take parsed options: one parse of the [exudyn] table per run, hooks that give
the same answers with the options passed in, and capabilities that depend on the element (beam3d adds anisotropic
bending)."""

from __future__ import annotations

import pytest

import exudyn_model
import scenarios
from exudyn_model import options as options_module
from scenarios.model_interface import required_capabilities

FIXED_ANISOTROPIC = [
    "orbit.gravity=false",
    "booms.*.length_start_m=10.0",
    "booms.*.length_final_m=10.0",
    "booms.*.bending_stiffness_v_Nm2=78.5",
    "booms.*.bending_stiffness_w_Nm2=7.85",
    "output.duration_s=2.0",
    "output.step_s=0.25",
    'exudyn.element="beam3d"',
]


def test_capabilities_depend_on_the_element():
    """The cable declares what SPEC declares; beam3d adds anisotropic bending and drops what its path refuses
    (deployment, gravity on the booms, a driven or torqued hub, tip bodies, properties along the material), so an
    anisotropic fixed-length gravity-off scenario is applicable to it and the deploying one is not."""
    cable = exudyn_model.capabilities(exudyn_model.parse_options({}))
    beam3d = exudyn_model.capabilities(exudyn_model.parse_options({"element": "beam3d"}))
    assert cable == exudyn_model.SPEC.default_capabilities()
    assert "anisotropic_bending" in beam3d and "anisotropic_bending" not in cable
    assert not beam3d & {"deployment", "gravity_gradient_on_booms", "driven_hub", "tip_masses", "varying_properties"}
    fixed = scenarios.load("spin_deploy_flexible", FIXED_ANISOTROPIC)
    assert required_capabilities(fixed) <= beam3d and not required_capabilities(fixed) <= cable
    assert not required_capabilities(scenarios.load("spin_deploy_flexible")) <= beam3d


@pytest.mark.parametrize(
    "name", ["spin_deploy_flexible", "gg_pitch_impulse_deploying_flexible", "torque_spinup_deploying_booms"]
)
def test_hooks_take_the_parsed_options(name):
    """check_scenario, estimate_cost_s, refinements and switches give the same answers whether they parse the table
    or are handed the parsed options."""
    sc = scenarios.load(name, ["exudyn.elements_per_boom=4", "exudyn.step_s=2.0"])
    opts = exudyn_model.parse_options(sc.model_table("exudyn"))
    assert exudyn_model.estimate_cost_s(sc, opts) == exudyn_model.estimate_cost_s(sc)
    assert exudyn_model.check_scenario(sc, opts) is None and exudyn_model.check_scenario(sc) is None
    assert exudyn_model.SPEC.studies.refinements(sc, opts) == exudyn_model.refinements(sc, opts)
    assert exudyn_model.SPEC.studies.switches(sc, opts) == exudyn_model.switches(sc, opts)
    if name == "gg_pitch_impulse_deploying_flexible":  # 50 orbits at 1e-6 s steps: more than the bound allows
        small = scenarios.load(name, ["exudyn.min_step_s=1e-6", "output.duration_orbits=50"])
        with pytest.raises(ValueError, match=r"exudyn\.min_step_s"):
            exudyn_model.check_scenario(small, exudyn_model.parse_options(small.model_table("exudyn")))


def test_a_run_parses_its_options_once(monkeypatch):
    """simulate parses the [exudyn] table once when given no options and never when given them (it was parsed per
    boom, per split and per ANCF element before): a deploying run with splits and rate jumps, and the beam3d path."""
    pytest.importorskip("exudyn")
    calls = [0]
    parse = options_module.parse_options

    def counting(table):
        calls[0] += 1
        return parse(table)

    monkeypatch.setattr(options_module, "parse_options", counting)
    for sc in (
        scenarios.load("spin_deploy_flexible", ["output.duration_s=40.0"]),
        scenarios.load("spin_deploy_flexible", FIXED_ANISOTROPIC),
    ):
        calls[0] = 0
        exudyn_model.simulate(sc)
        assert calls[0] == 1
        opts = parse(sc.model_table("exudyn"))
        calls[0] = 0
        exudyn_model.simulate(sc, opts)
        assert calls[0] == 0
