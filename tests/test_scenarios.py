"""The scenario layer: library, validation errors that name the key, overrides, output grid."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from scenarios import ScenarioError, apply_overrides, library_paths, list_library, load
from scenarios.schema import Scenario

MINIMAL = {
    "name": "tiny",
    "source": "test",
    "hub": {"mass_kg": 10.0, "inertia_kgm2": [1.0, 2.0, 2.5]},
    "booms": [
        {
            "name": "b1",
            "direction": [1.0, 0.0, 0.0],
            "normal": [0.0, 0.0, 1.0],
            "density_kgpm": 0.1,
            "bending_stiffness_Nm2": 5.0,
            "length_start_m": 1.0,
            "length_final_m": 3.0,
            "deploy_rate_mps": 0.5,
        }
    ],
    "output": {"duration_s": 10.0, "step_s": 1.0},
}


def build(overrides: list[str] = ()) -> Scenario:
    return Scenario.from_dict(apply_overrides(MINIMAL, overrides))


def test_library_loads_and_is_consistent():
    """Every library file validates, names equal file stems, each cites a source; the paper figures are all there."""
    scenarios = list_library()
    assert len(scenarios) == len(library_paths()) >= 20
    tags = {t for s in scenarios for t in s.tags}
    for fig in ("fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "fig10", "fig11"):
        assert fig in tags, f"no library scenario reproduces {fig}"
    for s in scenarios:
        assert s.source.strip()
        if "paper" in s.tags:
            assert s.source.startswith("Lips & Modi"), s.name
            assert s.assumptions, f"{s.name}: paper scenarios state what the paper leaves open"


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("colour=3", "colour"),
        ("orbit.altitude_m=3", "orbit.altitude_m"),
        ("booms.1.lenght_start_m=3", "booms[1].lenght_start_m"),
        ("hub.mass_kg='heavy'", "hub.mass_kg"),
        ("hub.mass_kg=-1", "hub.mass_kg"),
        ("booms.1.length_start_m=-1.0", "booms[1].length_start_m"),
        ("booms.1.length_final_m=0.5", "booms[1].length_final_m"),
        ("booms.1.direction=[0, 0, 0]", "booms[1].direction"),
        ("booms.1.normal=[2, 0, 0]", "booms[1].normal"),
        ("booms.1.rigid=1", "booms[1].rigid"),
        ("hub.inertia_kgm2=[1.0, -2.0, 2.5]", "hub.inertia_kgm2"),
        ("hub.inertia_kgm2=[1.0, 1.0, 5.0]", "hub.inertia_kgm2"),
        ("hub.inertia_kgm2=[[1, 0.5, 0], [0, 2, 0], [0, 0, 2.5]]", "hub.inertia_kgm2"),
        ("orbit.eccentricity=1.2", "orbit.eccentricity"),
        ("initial.yaw_deg=95.0", "initial.yaw_deg"),
        ("output.step_s=0", "output.step_s"),
        ("reference.modes_per_direction=0", "reference.modes_per_direction"),
        ("reference.method='Euler'", "reference.method"),
        ("booms.1.deploy_rate_mps=0.0", "booms[1].deploy_rate_mps"),
        ("booms.1.tip_v_initial_fraction=0.9", "booms[1].tip_v_initial_fraction"),
    ],
)
def test_bad_input_names_the_key(override, key):
    """Unknown keys, wrong types and inconsistent values raise ScenarioError naming the dotted key."""
    with pytest.raises(ScenarioError) as err:
        build([override])
    assert str(err.value).startswith(key + ":"), str(err.value)


def test_rate_given_twice_is_rejected():
    """An angle rate given both relative to theta' and in rad/s in one file is ambiguous (an override of one of
    them replaces the other instead)."""
    data = apply_overrides(MINIMAL, [])
    data["initial"] = {"roll_rate_radps": 0.1, "roll_rate_thetadot": 1.0}
    with pytest.raises(ScenarioError, match=r"initial.roll_rate_radps"):
        Scenario.from_dict(data)
    sc = build(["initial.roll_rate_radps=0.1", "initial.roll_rate_thetadot=1.0"])
    assert sc.initial.roll_rate_radps == pytest.approx(sc.orbit.kepler.mean_motion_radps)


def test_duplicate_boom_names_rejected():
    data = apply_overrides(MINIMAL, [])
    data["booms"].append(dict(data["booms"][0]))
    with pytest.raises(ScenarioError, match="unique"):
        Scenario.from_dict(data)


def test_thetadot_rates_use_the_orbital_rate_at_t0():
    """`pitch_rate_thetadot = 1` means dphi/dt(0) = theta'(0), for an eccentric orbit taken at t = 0 (perigee)."""
    sc = build(["initial.pitch_rate_thetadot=1.0", "orbit.eccentricity=0.2"])
    kep = sc.orbit.kepler
    expected = kep.mean_motion_radps * (1 + 0.2) ** 2 / (1 - 0.2**2) ** 1.5
    assert sc.initial.pitch_rate_radps == pytest.approx(expected, rel=1e-12)


def test_angles_in_degrees_stored_in_radians():
    sc = build(["initial.roll_deg=30.0", "orbit.true_anomaly0_deg=90.0"])
    assert sc.initial.roll_rad == pytest.approx(math.pi / 6)
    assert sc.orbit.true_anomaly0_rad == pytest.approx(math.pi / 2)


def test_deployment_profile_from_rate():
    """Constant-rate deployment: L(t) ramps from deploy_start_s; rate right-continuous; breakpoints at start/stop."""
    sc = build(["booms.1.deploy_start_s=2.0"])
    prof = sc.booms[0].profile
    assert prof.length_at(0.0) == 1.0
    assert prof.length_at(3.0) == pytest.approx(1.5)
    assert prof.length_at(100.0) == 3.0
    assert prof.rate_at(1.999) == 0.0 and prof.rate_at(2.0) == 0.5 and prof.rate_at(6.0) == 0.0
    assert prof.breakpoints_s == (2.0, 6.0)


def test_deployment_profile_table():
    """A (t, L) table replaces the rate; inconsistent tables are refused with the key named."""
    base = ["booms.1.deploy_rate_mps", "booms.1.length_final_m"]
    data = apply_overrides(MINIMAL, [])
    for k in base:
        data["booms"][0].pop(k.split(".")[-1])
    data["booms"][0].update(deploy_profile_t_s=[0.0, 1.0, 3.0], deploy_profile_length_m=[1.0, 2.0, 2.5])
    sc = Scenario.from_dict(data)
    prof = sc.booms[0].profile
    assert sc.booms[0].length_final_m == 2.5
    assert prof.rate_at(0.5) == pytest.approx(1.0) and prof.rate_at(2.0) == pytest.approx(0.25)
    assert prof.breakpoints_s == (0.0, 1.0, 3.0)
    for bad, key in [
        ({"deploy_profile_t_s": [0.0, 0.0, 3.0]}, "deploy_profile_t_s"),
        ({"deploy_profile_length_m": [1.0, 2.0, 1.5]}, "deploy_profile_length_m"),
        ({"deploy_profile_length_m": [1.0, 2.0]}, "deploy_profile_length_m"),
        ({"length_start_m": 0.5}, "deploy_profile_length_m"),
        ({"deploy_rate_mps": 0.1}, "deploy_rate_mps"),
    ]:
        broken = apply_overrides(data, [])
        broken["booms"][0].update(bad)
        with pytest.raises(ScenarioError) as err:
            Scenario.from_dict(broken)
        assert str(err.value).startswith(f"booms[1].{key}:"), str(err.value)


def test_overrides_select_booms_by_star_index_and_name():
    """`--set` reaches every boom, one by 1-based index, or one by name, and is validated like the file."""
    sc = load(
        "spin_deploy_flexible", ["booms.*.bending_stiffness_Nm2=1e9", "booms.2.rigid=true", "booms.boom3.rigid=true"]
    )
    assert all(b.bending_stiffness_v_Nm2 == 1e9 for b in sc.booms)
    assert [b.rigid for b in sc.booms] == [False, True, True, False]
    sc = load("spin_deploy_flexible", ["orbit.gravity=false"])
    assert sc.orbit.gravity is False
    with pytest.raises(ScenarioError, match="booms.9"):
        load("spin_deploy_flexible", ["booms.9.rigid=true"])
    with pytest.raises(ScenarioError, match="no boom named"):
        load("spin_deploy_flexible", ["booms.nope.rigid=true"])
    with pytest.raises(ScenarioError, match="expected dotted.key=value"):
        load("spin_deploy_flexible", ["orbit.gravity"])


def test_unknown_scenario_name():
    with pytest.raises(ScenarioError, match="unknown scenario"):
        load("no_such_case")


def test_output_grid():
    """The common grid is 0, step, ..., up to the duration; both models are asked for exactly these times."""
    sc = build(["output.duration_s=10.0", "output.step_s=3.0"])
    np.testing.assert_allclose(sc.times_s(), [0.0, 3.0, 6.0, 9.0])
    sc = build(["output.duration_s=9.0", "output.step_s=3.0"])
    np.testing.assert_allclose(sc.times_s(), [0.0, 3.0, 6.0, 9.0])


def test_content_hash_tracks_overrides():
    a, b = load("gg_pitch_impulse_fixed_rigid"), load("gg_pitch_impulse_fixed_rigid", ["output.step_s=5.0"])
    assert a.content_hash == load("gg_pitch_impulse_fixed_rigid").content_hash
    assert a.content_hash != b.content_hash


def test_library_files_carry_units_in_key_names():
    """Every numeric key of every library file ends in a unit suffix or is dimensionless by name."""
    dimensionless = {"eccentricity", "gravity", "rigid", "modes_per_direction", "foreshortening", "cm_shift"}
    dimensionless |= {"offsets", "rtol", "method", "quadrature_points", "shape_functions", "elements_per_boom"}
    dimensionless |= {"direction", "normal", "spectral_radius", "steps_per_bending_period", "name", "title", "tags"}
    units = ("_m", "_kg", "_s", "_deg", "_radps", "_kgm2", "_kgpm", "_Nm2", "_N", "_m3ps2", "_thetadot")
    units += ("_fraction", "_orbits", "_mps", "_m_per_s")
    # criteria metrics: dimensionless ratios, or in the unit of the channel they bound (docs/comparisons.md)
    dimensionless |= {"normalized", "peak_rel", "frequency_rel", "max_abs", "rms"}

    def walk(table, path):
        for key, value in table.items():
            if isinstance(value, dict):
                walk(value, f"{path}{key}.")
            elif isinstance(value, list) and value and isinstance(value[0], dict):
                for item in value:
                    walk(item, f"{path}{key}[].")
            elif isinstance(value, (int, float, list)) and not isinstance(value, bool) and key not in dimensionless:
                assert key.endswith(units) or key.startswith("newton_") or key.startswith("atol"), f"{path}{key}"

    for path in library_paths().values():
        walk(tomllib.loads(path.read_text()), "")
