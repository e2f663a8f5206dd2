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


def with_models(sc: Scenario) -> Scenario:
    """``sc`` after the built-in models' own checks of their options tables ([reference], [exudyn]) and of the
    bounds the scenario implies for each (``check_scenario``): each raises ScenarioError naming the key, as the
    comparisons run them before any model (``comparisons.core.registry.check_scenario``)."""
    import exudyn_model
    import reference_model

    for spec in (reference_model.SPEC, exudyn_model.SPEC):
        spec.check_scenario(sc, spec.options(sc))
    return sc


def build(overrides: list[str] = ()) -> Scenario:
    return with_models(Scenario.from_dict(apply_overrides(MINIMAL, overrides)))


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
        "spin_deploy_flexible", ["booms.*.bending_stiffness_Nm2=1e3", "booms.2.rigid=true", "booms.boom3.rigid=true"]
    )
    assert all(b.bending_stiffness_v_Nm2 == 1e3 for b in sc.booms)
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
    dimensionless |= {"axis"}  # [hub_drive] axis: a direction, as direction and normal
    units = ("_m", "_kg", "_s", "_deg", "_radps", "_kgm2", "_kgpm", "_Nm2", "_N", "_m3ps2", "_thetadot", "_rad")
    units += ("_fraction", "_orbits", "_mps", "_m_per_s", "_Nm")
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


# --------------------------------------------------------------------------- every bad input refused by name
def _refused(key: str, overrides: list[str] = (), data: dict | None = None) -> str:
    """Build MINIMAL (or ``data``) with overrides; assert a ScenarioError whose message starts with ``key:``."""
    with pytest.raises(ScenarioError) as err:
        with_models(Scenario.from_dict(apply_overrides(MINIMAL if data is None else data, overrides)))
    assert str(err.value).startswith(key + ":"), str(err.value)
    return str(err.value)


@pytest.mark.parametrize(
    "bad", ["../../../x", "/etc/passwd", "a/b", "a\\b", "x\x00y", "a" * 300, ".hidden", "", "a b", "x\n", "é"]
)
def test_unsafe_scenario_and_boom_names_are_refused(bad):
    """Names become file names and entity paths: traversal, absolute paths, NUL bytes, 300 characters, hidden
    files, whitespace, a trailing newline (which a bare `$` would admit) and non-ASCII letters are refused naming
    `name` / `booms[1].name`, by the exported SAFE_NAME_PATTERN."""
    from scenarios.schema import SAFE_NAME_PATTERN, check_safe_name, is_safe_name

    data = apply_overrides(MINIMAL, [])
    data["name"] = bad
    _refused("name", data=data)
    data = apply_overrides(MINIMAL, [])
    data["booms"][0]["name"] = bad
    _refused("booms[1].name", data=data)
    assert not is_safe_name(bad) and SAFE_NAME_PATTERN.startswith("^")
    with pytest.raises(ScenarioError, match=r"^out\.dir: "):
        check_safe_name(bad, "out.dir")


def test_safe_names_accepted_and_library_names_pass():
    """The pattern admits letters, digits, `_ . -`, a 100-character name, and every library scenario and boom."""
    from scenarios.schema import check_safe_name, is_safe_name

    for good in ("a", "x.toml", "paper-coarse", "gg_roll_rate_0p25", "A" * 100, "-x", "_"):
        assert check_safe_name(good, "k") == good
    assert not is_safe_name("A" * 101) and not is_safe_name(3)
    for sc in list_library():
        assert is_safe_name(sc.name) and all(is_safe_name(b.name) for b in sc.booms)


BIG = 10**400


@pytest.mark.parametrize(
    ("table", "key", "value", "name"),
    [
        ("hub", "mass_kg", BIG, "hub.mass_kg"),
        ("hub", "inertia_kgm2", [1.0, BIG, 2.5], "hub.inertia_kgm2"),
        ("hub", "inertia_kgm2", [[BIG, 0, 0], [0, 2, 0], [0, 0, 2.5]], "hub.inertia_kgm2"),
        ("booms", "attach_m", [0.0, BIG, 0.0], "booms[1].attach_m"),
        ("booms", "density_kgpm", -BIG, "booms[1].density_kgpm"),
        ("output", "duration_s", BIG, "output.duration_s"),
        ("exudyn", "elements_per_boom", BIG, "exudyn.elements_per_boom"),
        pytest.param("reference", "quadrature_points", 10**5000, "reference.quadrature_points", id="5000-digits"),
        ("initial", "roll_rate_thetadot", BIG, "initial.roll_rate_thetadot"),
    ],
)
def test_huge_integers_are_refused_by_name(table, key, value, name):
    """TOML integers are arbitrary precision (tomllib): a 400-digit (or 5000-digit, beyond Python's str
    conversion limit) integer where a number is expected is a ScenarioError naming the key, not OverflowError."""
    data = apply_overrides(MINIMAL, [])
    (data["booms"][0] if table == "booms" else data.setdefault(table, {}))[key] = value
    message = _refused(name, data=data)
    assert len(message) < 1000


def test_huge_numbers_from_overrides_and_files(tmp_path):
    """`--set k=1e400` parses as TOML inf (refused as not finite), a 400-digit integer as an int (refused as out of
    range), a 5000-digit one makes tomllib raise ValueError (refused naming the --set key); the same in a file."""
    _refused("hub.mass_kg", ["hub.mass_kg=1e400"])
    _refused("hub.mass_kg", ["hub.mass_kg=" + "9" * 400])
    with pytest.raises(ScenarioError, match=r"--set hub\.mass_kg"):
        build(["hub.mass_kg=" + "9" * 5000])
    with pytest.raises(ScenarioError, match="nesting|recursion|cannot be parsed"):
        build(["hub.mass_kg=" + "[" * 5000 + "]" * 5000])
    path = tmp_path / "huge.toml"
    path.write_text(load_text("gg_pitch_impulse_fixed_rigid").replace("mass_kg = ", "mass_kg = " + "9" * 5000 + " #"))
    with pytest.raises(ScenarioError, match="huge.toml"):
        load(path)


def load_text(name: str) -> str:
    return library_paths()[name].read_text()


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("hub.inertia_kgm2=[true, true, true]", "hub.inertia_kgm2"),
        ("hub.inertia_kgm2=[[true, false, false], [false, true, false], [false, false, true]]", "hub.inertia_kgm2"),
        ("hub.inertia_kgm2=[1.0, 2.0]", "hub.inertia_kgm2"),
        ("hub.inertia_kgm2=[[1.0, 0.0, 0.0], 2.0, 2.5]", "hub.inertia_kgm2"),
        ("hub.inertia_kgm2=3.0", "hub.inertia_kgm2"),
        ("hub.mass_kg=true", "hub.mass_kg"),
        ("hub.box_size_m=[1.0, true, 1.0]", "hub.box_size_m"),
        ("booms.1.attach_m=[true, 0.0, 0.0]", "booms[1].attach_m"),
        ("booms.1.direction=[1, false, 0]", "booms[1].direction"),
        ("booms.1.density_kgpm=true", "booms[1].density_kgpm"),
        ("reference.modes_per_direction=true", "reference.modes_per_direction"),
        ("exudyn.elements_per_boom=2.0", "exudyn.elements_per_boom"),
        ("output.step_s=false", "output.step_s"),
        ("initial.roll_rate_thetadot=true", "initial.roll_rate_thetadot"),
    ],
)
def test_booleans_are_not_numbers(override, key):
    """TOML booleans are Python bools, which are ints: everywhere a number or a list of numbers is read, `true`
    is refused naming the key (the 3-vector inertia shortcut used to turn [true, true, true] into ones)."""
    _refused(key, [override])


def test_boolean_profile_entries_refused():
    """deploy_profile_* lists are numbers too."""
    data = apply_overrides(MINIMAL, [])
    data["booms"][0].pop("deploy_rate_mps")
    data["booms"][0].update(deploy_profile_t_s=[0.0, True], deploy_profile_length_m=[1.0, 3.0])
    _refused("booms[1].deploy_profile_t_s", data=data)


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        # ZeroDivisionError in the Kepler orbit before ranges existed
        (["orbit.earth_radius_m=1e-300", "orbit.perigee_altitude_m=0"], "orbit.earth_radius_m"),
        (["orbit.mu_m3ps2=1e-300"], "orbit.mu_m3ps2"),
        (["orbit.eccentricity=0.999"], "orbit.eccentricity"),
        (["orbit.earth_radius_m=100.0", "orbit.perigee_altitude_m=0.0"], "orbit.perigee_altitude_m"),
        # a deployment lasting 1e-298 s: division by zero in both models
        (["booms.*.deploy_rate_mps=1e300"], "booms[1].deploy_rate_mps"),
        # rate within range, but the deployment is too short to represent after a late start
        (["booms.1.deploy_start_s=1e9", "booms.1.length_final_m=1.0000000000001"], "booms[1].deploy_rate_mps"),
        # the reference model hung: 10 samples but a 1e300 s integration
        (["output.duration_s=1e300", "output.step_s=1e299"], "output.duration_s"),
        (["output.duration_s=1e8", "output.step_s=1e6"], "output.duration_s"),  # 7 000 orbits
        (["output.duration_orbits=1e3"], "output.duration_orbits"),
        (["orbit.perigee_altitude_m=1e12", "output.duration_orbits=50"], "output.duration_orbits"),  # 1e16 s
        (["output.duration_s=1e6", "output.step_s=0.1"], "output.step_s"),  # 1e7 samples
        (["output.step_s=20.0"], "output.step_s"),  # beyond the 10 s duration
        # hangs: an astronomically fast initial rate
        (["initial.roll_rate_thetadot=1e300"], "initial.roll_rate_thetadot"),
        (["initial.roll_rate_thetadot=1e5"], "initial.roll_rate_thetadot"),  # in range, but 46 rad/s
        (["initial.pitch_rate_radps=11.0"], "initial.pitch_rate_radps"),
        # in range, but 3e4 revolutions
        (["initial.pitch_rate_radps=10.0", "output.duration_s=20000.0", "output.step_s=10.0"], "output.duration_s"),
        (["initial.pitch_rate_radps=10.0", "output.duration_orbits=1.5"], "output.duration_orbits"),
        # the Exudyn step rule at its floor (a 1 cm boom's T1/80 is below 1e-6 s): 100 s / 1e-6 s
        (["exudyn.min_step_s=1e-6", "booms.1.length_start_m=0.01", "output.duration_s=100.0"], "exudyn.min_step_s"),
        (["exudyn.min_step_s=5.0"], "exudyn.min_step_s"),  # above step_s
        (["exudyn.elements_per_boom=100000000000"], "exudyn.elements_per_boom"),  # "Unable to allocate 71 PiB"
        (["reference.quadrature_points=100000000000"], "reference.quadrature_points"),
        (["reference.modes_per_direction=9"], "reference.modes_per_direction"),
        (["reference.rtol=1e-20"], "reference.rtol"),
        (["exudyn.spectral_radius=-0.1"], "exudyn.spectral_radius"),
        (["booms.1.length_final_m=2e4"], "booms[1].length_final_m"),
        (["hub.inertia_kgm2=[1e-9, 1e-9, 1e-9]"], "hub.inertia_kgm2"),
        (["initial.yaw_deg=89.95"], "initial.yaw_deg"),
        (["criteria.large_excursion_angle_deg=1e3"], "criteria.large_excursion_angle_deg"),
        (["criteria.instability_angle_deg=1e3"], "criteria.instability_angle_deg"),  # its deprecated name
    ],
)
def test_values_that_break_the_models_are_refused(overrides, key):
    """Valid-looking values that crashed or hung a model, and the scenario-wide bounds (output samples, duration
    in orbits, angular rate, revolutions, Exudyn steps, orbit radius against boom reach, deployment rate) that
    stop them: each is a ScenarioError naming the key to change. Bounds: scenarios.schema.RANGES / IMPLIED_BOUNDS."""
    _refused(key, overrides)


def test_bending_cycles_bounded():
    """Stiff short booms: EI = 1e9 on the 5 m spinning booms is 1e7 cycles of mode 4 in 0.1 orbit (the reference
    model hung on 20 s of it), refused naming the stiffness; the same booms made rigid, or EI = 1e3, are accepted.
    The cycle count is exact for a constant-rate deployment: checked against a fine trapezoidal integration."""
    from reference_model.method import bending_cycles
    from scenarios.shapes import CANTILEVER_BETAS

    with pytest.raises(ScenarioError, match=r"booms\[1\]\.bending_stiffness_Nm2: mode 4 .* oscillates"):
        with_models(load("spin_deploy_flexible", ["booms.*.bending_stiffness_Nm2=1e9"]))
    with_models(load("spin_deploy_flexible", ["booms.*.bending_stiffness_Nm2=1e9", "booms.*.rigid=true"]))
    with_models(load("spin_deploy_flexible", ["booms.*.bending_stiffness_Nm2=1e3"]))
    _refused(
        "booms[1].bending_stiffness_v_Nm2",
        ["booms.1.bending_stiffness_v_Nm2=1e12", "booms.1.bending_stiffness_w_Nm2=1.0"],
    )
    sc = build(["booms.1.deploy_start_s=2.0", "output.duration_s=5.0", "reference.modes_per_direction=3"])
    b = sc.booms[0]
    t = np.linspace(0.0, 5.0, 200001)
    omega = CANTILEVER_BETAS[2] ** 2 * np.sqrt(5.0 / 0.1) / b.length_m_at(t) ** 2
    expected = np.sum((omega[1:] + omega[:-1]) / 2 * np.diff(t)) / (2 * np.pi)
    assert bending_cycles(b, 3, 5.0) == pytest.approx(expected, rel=1e-8)


def test_deployment_profile_slope_bounded():
    """A (t, L) table may not deploy faster than the rate bound (10 m/s) on any segment: 2 m in 0.01 s is refused
    naming deploy_profile_t_s."""
    data = apply_overrides(MINIMAL, [])
    data["booms"][0].pop("deploy_rate_mps")
    data["booms"][0].update(deploy_profile_t_s=[0.0, 0.01], deploy_profile_length_m=[1.0, 3.0])
    _refused("booms[1].deploy_profile_t_s", data=data)


def test_non_tables_and_non_lists_are_refused():
    """A nested table replaced by a scalar, booms by a table or by a list of scalars, the scenario by a list: named
    errors, not TypeError."""
    data = apply_overrides(MINIMAL, [])
    data["hub"] = 3
    _refused("hub", data=data)
    data = apply_overrides(MINIMAL, [])
    data["booms"] = {"name": "b1"}
    _refused("booms", data=data)
    data["booms"] = [1, 2]
    _refused("booms[1]", data=data)
    with pytest.raises(ScenarioError, match="^scenario:"):
        Scenario.from_dict([1, 2])  # type: ignore[arg-type]
    data = apply_overrides(MINIMAL, [])
    for key in ("large_excursion_channels", "instability_channels"):  # the key and its deprecated name
        data["criteria"] = {key: [["roll_rad"]]}
        _refused(f"criteria.{key}", data=data)


def test_override_errors_are_named():
    """Malformed --set items: booms that are not an array of tables, empty key segments, a multi-line value, a
    non-string, non-pair item."""
    data = apply_overrides(MINIMAL, [])
    data["booms"] = 3
    with pytest.raises(ScenarioError, match=r"--set booms\.\*\.rigid"):
        apply_overrides(data, ["booms.*.rigid=true"])
    data["booms"] = [3]
    with pytest.raises(ScenarioError, match=r"--set booms\.1\.rigid"):
        apply_overrides(data, ["booms.1.rigid=true"])
    with pytest.raises(ScenarioError, match="empty segment"):
        apply_overrides(MINIMAL, ["orbit..x=1"])
    with pytest.raises(ScenarioError, match="one line"):
        apply_overrides(MINIMAL, ["title='a'\nname='b'"])
    with pytest.raises(ScenarioError, match="--set"):
        apply_overrides(MINIMAL, [3])  # type: ignore[list-item]


# --------------------------------------------------------------------------- documented ranges: one source
def _generated_block(doc: str, marker: str) -> str:
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / doc).read_text()
    start = text.index("-->\n", text.index(f"<!-- {marker}:begin")) + 4
    return text[start : text.index(f"<!-- {marker}:end -->")].strip()


def test_range_table_in_docs_is_generated_from_the_code():
    """docs/scenarios.md's range tables are exactly `range_table_markdown()` (from scenarios.schema.RANGES and
    IMPLIED_BOUNDS), and each built-in model's options table in its own doc is its `options_markdown()` (from its
    OPTION_RANGES and bounds): the docs cannot drift from the checks. To regenerate, replace the block between the
    `ranges:begin` / `ranges:end` (`options:begin` / `options:end`) markers with the function's output."""
    from exudyn_model.options import options_markdown as exudyn_markdown
    from reference_model.options import options_markdown as reference_markdown
    from scenarios.schema import range_table_markdown

    assert _generated_block("scenarios.md", "ranges") == range_table_markdown(), "docs/scenarios.md: regenerate"
    assert _generated_block("reference-model.md", "options") == reference_markdown(), "reference-model.md: stale"
    assert _generated_block("exudyn-model.md", "options") == exudyn_markdown(), "exudyn-model.md: stale"


def _all_ranges() -> dict:
    """The schema's ranges and the built-in models' option ranges (disjoint: the models' keys carry their table)."""
    from exudyn_model.options import OPTION_RANGES as EXUDYN
    from reference_model.options import OPTION_RANGES as REFERENCE
    from scenarios.schema import RANGES

    assert not (set(RANGES) & set(REFERENCE)) and not (set(RANGES) & set(EXUDYN))
    return {**RANGES, **REFERENCE, **EXUDYN}


def _every_numeric_key_read() -> set[str]:
    """Range patterns of every key a Table reads as a number on the library, through the schema and the built-in
    models' option parsers (recorded through scenarios.tables.range_for)."""
    import scenarios.tables as tables

    seen: set[str] = set()
    real = tables.range_for

    def spy(key, ranges):
        seen.add(tables.range_pattern(key))
        return real(key, ranges)

    tables.range_for = spy
    try:
        for path in library_paths().values():
            with_models(load(path))
        build(["initial.roll_rate_radps=0.1", "initial.yaw_rate_radps=0.0", "initial.pitch_rate_radps=0.0"])
        build(
            [
                "booms.1.bending_stiffness_v_Nm2=1.0",
                "booms.1.bending_stiffness_w_Nm2=2.0",
                "exudyn.axial_stiffness_N=1e5",
                "exudyn.beam3d_shear_stiffness_N=1e5",
                "exudyn.beam3d_torsional_stiffness_Nm2=10.0",
            ]
        )
        build(["criteria.limits.pitch_rad.reason='r'", *[f"criteria.limits.pitch_rad.{m}=0.1" for m in
              ("max_abs", "rms", "normalized", "peak_rel", "frequency_rel", "phase_rad")]])  # fmt: skip
        for table, lists in (
            ("distribution", {"material_coordinate_m": [0.0, 1.0, 1.0, 3.0], "density_kgpm": [1.0, 1.0, 2.0, 2.0],
                              "bending_stiffness_v_Nm2": [1.0] * 4, "bending_stiffness_w_Nm2": [2.0] * 4}),
            ("distribution", {"material_coordinate_m": [0.0, 3.0], "bending_stiffness_Nm2": [1.0, 2.0]}),
            ("taper", {"density_tip_kgpm": 1.0, "density_root_kgpm": 2.0, "bending_stiffness_tip_Nm2": 1.0,
                       "bending_stiffness_root_Nm2": 2.0}),
            ("taper", {f"bending_stiffness_{d}_{end}_Nm2": 1.0 for d in "vw" for end in ("tip", "root")}),
        ):  # fmt: skip
            build([f"booms.1.{table}.{k}={v!r}" for k, v in lists.items()])
        data = apply_overrides(MINIMAL, [])
        data["booms"][0].pop("deploy_rate_mps")
        data["booms"][0].update(deploy_profile_t_s=[0.0, 4.0], deploy_profile_length_m=[1.0, 3.0])
        with_models(Scenario.from_dict(data))
        for key in ("roll", "yaw", "pitch"):
            build([f"initial.{key}_rate_thetadot=0.5", f"initial.{key}_deg=1.0"])
        build(["output.duration_orbits=0.001"])
        build(["criteria.instability_angle_deg=30.0"])  # the deprecated name of criteria.large_excursion_angle_deg
        build(["booms.1.mode1_v_initial_fraction=0.01", "booms.1.mode1_w_initial_fraction=-0.01"])
        build(["hub_drive.axis=[0.0, 0.0, 1.0]", "hub_drive.t_s=[0.0, 1.0]", "hub_drive.angle_rad=[0.0, 0.5]",
               "hub_drive.rate_radps=[0.0, 1.0]"])  # fmt: skip
    finally:
        tables.range_for = real
    return seen


def test_every_numeric_key_has_a_range_and_every_range_a_key():
    """Each numeric key the schema or a built-in model reads has a range entry (else range_for raises KeyError), and
    each entry is read by some scenario (no stale, undocumented-in-code rows)."""
    assert _every_numeric_key_read() == set(_all_ranges())


def _outside(r) -> list[float]:
    step = 1 if r.integer else max(abs(r.lo), abs(r.hi)) * 1e-3
    return [r.lo - step, r.hi + step]


_LIST_KEYS = {"hub.inertia_kgm2", "hub.box_size_m", "booms[*].attach_m", "booms[*].direction", "booms[*].normal"}
#: [hub_drive] keys: the other keys of the table each needs, and how the value under test is placed
_SPIN = {"axis": "[0.0, 0.0, 1.0]", "spinup_rate_radps": "0.1", "spinup_time_s": "10.0"}
_RATES = {"axis": "[0.0, 0.0, 1.0]", "t_s": "[0.0, 1e3]", "rate_radps": "[0.1, 0.1]"}
_HUB_DRIVE = {
    "hub_drive.axis": _SPIN,
    "hub_drive.spinup_rate_radps": _SPIN,
    "hub_drive.spinup_time_s": _SPIN,
    "hub_drive.t_s": _RATES,
    "hub_drive.rate_radps": _RATES,
    "hub_drive.angle_rad": _RATES,
}
_HUB_DRIVE_VALUE = {
    "hub_drive.axis": "[{value}, 0.0, 1.0]",
    "hub_drive.spinup_rate_radps": "{value}",
    "hub_drive.spinup_time_s": "{value}",
    "hub_drive.t_s": "[{value}, 1e9]",
    "hub_drive.rate_radps": "[{value}, 0.1]",
    "hub_drive.angle_rad": "[{value}, 0.0]",
}
_LIST_KEYS |= {"booms[*].tip_inertia_kgm2"}
#: [hub_torque] keys: the whole table (two entries), the value under test as the first entry of its key
_TORQUE = {"t_s": "[0.0, 1.0]", "torque_x_Nm": "[0.0, 0.0]", "torque_y_Nm": "[0.0, 0.0]", "torque_z_Nm": "[0.0, 0.0]"}
_HUB_TORQUE_VALUE = {
    "hub_torque.t_s": "[{value}, 1e9]",
    "hub_torque.torque_x_Nm": "[{value}, 0.0]",
    "hub_torque.torque_y_Nm": "[{value}, 0.0]",
    "hub_torque.torque_z_Nm": "[{value}, 0.0]",
}


def _range_overrides(pattern: str, value) -> tuple[list[str], str]:
    """Overrides that set one concrete instance of a range pattern to ``value`` (lists: one entry), and its key."""
    key = pattern.replace("booms[*].", "booms[1].").replace("criteria.limits.*.", "criteria.limits.pitch_rad.")
    target = key.replace("booms[1].", "booms.1.")
    extra = ["criteria.limits.pitch_rad.reason='r'"] if key.startswith("criteria.limits") else []
    if pattern in _LIST_KEYS:
        fill = {"hub.inertia_kgm2": 2.0, "booms[*].direction": 1.0, "booms[*].normal": 1.0}.get(pattern, 0.5)
        return [*extra, f"{target}=[{value!r}, {fill}, {fill}]"], key
    if pattern in _HUB_DRIVE:  # the key in a [hub_drive] table of the other keys it needs
        return [f"hub_drive.{k}={v}" for k, v in _HUB_DRIVE[pattern].items()] + [
            f"{target}={_HUB_DRIVE_VALUE[pattern].format(value=repr(value))}"
        ], key
    if pattern.startswith("booms[*].distribution."):  # one entry of a list, beside the stations of MINIMAL's boom
        name = pattern.rpartition(".")[2]
        if name == "material_coordinate_m":
            mine = f"[{value!r}, 3.0]" if value <= 0.0 else f"[0.0, {value!r}]"
            return [f"{target}={mine}", "booms.1.distribution.density_kgpm=[1.0, 1.0]"], key
        return [f"{target}=[{value!r}, {value!r}]", "booms.1.distribution.material_coordinate_m=[0.0, 3.0]"], key
    if pattern.startswith("booms[*].taper."):  # the end under test and its partner at the other end
        name = pattern.rpartition(".")[2]
        partner = name.replace("_tip_", "_root_") if "_tip_" in name else name.replace("_root_", "_tip_")
        return [f"{target}={value!r}", f"booms.1.taper.{partner}=1.0"], key
    if pattern in _HUB_TORQUE_VALUE:  # the key in a whole [hub_torque] table
        return [f"hub_torque.{k}={v}" for k, v in _TORQUE.items()] + [
            f"{target}={_HUB_TORQUE_VALUE[pattern].format(value=repr(value))}"
        ], key
    if pattern.startswith("booms[*].deploy_profile"):
        other = "length_m" if pattern.endswith("t_s") else "t_s"
        partner = "[1.0, 3.0]" if other == "length_m" else "[0.0, 1e9]"
        mine = f"[{value!r}, 1e9]" if other == "length_m" else f"[{value!r}, 1e4]"
        return [f"{target}={mine}", f"booms.1.deploy_profile_{other}={partner}"], key
    assert pattern in _all_ranges()
    return [*extra, f"{target}={value!r}"], key


@pytest.mark.parametrize("pattern", sorted(_all_ranges()))
def test_every_documented_range_is_enforced(pattern):
    """Just outside either end of each documented range (by 1e-3 of its magnitude, or 1 for integers) the key is
    refused naming it; at the ends themselves, the range check does not fire (another check may). The schema's
    ranges and the built-in models' option ranges alike."""
    r = _all_ranges()[pattern]
    for value in _outside(r):
        overrides, key = _range_overrides(pattern, value)
        message = _refused(key, overrides)
        assert "documented range" in message or "principal moments" in message, message
    for value in (r.lo, r.hi):
        overrides, key = _range_overrides(pattern, int(value) if r.integer else value)
        try:
            build(overrides)
        except ScenarioError as exc:
            assert not (str(exc).startswith(key) and "outside the documented range" in str(exc)), str(exc)


def test_ranges_admit_the_library_sweeps_and_suites():
    """Every library scenario, every suite entry (with its overrides) and every case of every sweep spec in
    scenarios/sweeps/ (grid points, or the corners of a sampled box) validates: the ranges and implied bounds
    refuse nothing the project itself runs."""
    import itertools
    from pathlib import Path

    from scenarios.suites import suite, suite_names

    for name in library_paths():
        load(name)
    for s in suite_names():
        for entry in suite(s):
            entry.load()
    for spec_path in sorted((Path(__file__).parents[2] / "scenarios" / "sweeps").glob("*.toml")):
        spec = tomllib.loads(spec_path.read_text())
        # a [grid] of values, or a [sample] of [low, high] ranges (every corner of the box is checked)
        axes = spec.get("grid") or spec.get("sample", {}).get("ranges", {})
        for combo in itertools.product(*axes.values()):
            load(spec["base"], [*spec.get("set", []), *(f"{k}={v}" for k, v in zip(axes, combo))])


def test_kepler_converges_at_the_eccentricity_bound():
    """The eccentricity range ends at 0.95 because Kepler's equation must be solved: at the bound, Newton's
    iteration (50 steps) satisfies M = E - e sin E to 1e-12 over a whole orbit."""
    from scenarios.orbit import KeplerOrbit
    from scenarios.schema import RANGES

    e = RANGES["orbit.eccentricity"].hi
    kep = KeplerOrbit(3.986004418e14, 7.0e6, e)
    t = np.linspace(0.0, kep.period_s, 20001)
    E = kep.eccentric_anomaly_rad(t)
    assert np.abs(E - e * np.sin(E) - kep.mean_motion_radps * t).max() < 1e-12


# --------------------------------------------------------------------------- suites
@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("s = 3\n", "suite s: expected a table"),
        ("[s]\nscenarios = 3\n", "suite s: scenarios"),
        ("[s]\nscenarios = [3]\n", r"suite s: scenarios\[1\]"),
        ("[s]\nscenarios = [{ set = [] }]\n", r"suite s: scenarios\[1\]\.name"),
        ('[s]\nscenarios = [{ name = "gg_roll_rate_1p0", set = "x=1" }]\n', r"suite s: scenarios\[1\]\.set"),
        ('[s]\nscenarios = [{ name = "gg_roll_rate_1p0", sets = [] }]\n', r"suite s: scenarios\[1\]: unknown keys"),
        ('[s]\nscenarios = ["no_such_case"]\n', r"suite s: scenarios\[1\]: scenario 'no_such_case'"),
        ('[s]\ntags = "paper"\n', "suite s: tags"),
        ("[s]\nset = [1]\n", "suite s: set"),
        ("[s]\ndescription = 3\n", "suite s: description"),
        ("[s\n", "invalid TOML"),
        ("[t]\n", "unknown suite"),
    ],
)
def test_malformed_suites_are_refused_by_name(tmp_path, text, match):
    """scenarios/suites.toml entries are validated: each malformed entry is a ScenarioError naming the suite and
    key (it used to be KeyError / TypeError)."""
    from scenarios.suites import describe, suite

    path = tmp_path / "suites.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=match):
        suite("s", file=path)
    if "description" in text or "expected a table" in match:
        with pytest.raises(ScenarioError, match=match):
            describe("s", file=path)


def test_suites_file_not_utf8(tmp_path):
    """A suites file that is not UTF-8 is refused naming it."""
    from scenarios.suites import suite_names

    path = tmp_path / "suites.toml"
    path.write_bytes(b"[s]\ndescription = '\xff'\n")
    with pytest.raises(ScenarioError, match="suites.toml: not UTF-8"):
        suite_names(file=path)


def test_profile_length_at_a_float_is_numpy_interp_bit_for_bit():
    """``DeploymentProfile.length_at`` takes a Python path for one float (the Exudyn model's output rows ask for
    single times): it must equal ``numpy.interp`` exactly (same formula, same IEEE operations), at random times, at
    every breakpoint, between them, outside the table, and for NaN and +-inf; arrays still go through numpy."""
    from scenarios.schema import DeploymentProfile

    rng = np.random.default_rng(3)
    profiles = [b.profile for name in ("spin_deploy_flexible", "gg_pitch_impulse_deploying_flexible")
                for b in load(name).booms]  # fmt: skip
    profiles.append(DeploymentProfile((0.0, 10.0, 25.0, 31.5), (1.0, 4.0, 4.0, 9.5)))  # a hold between two ramps
    for prof in profiles:
        t = np.array(prof.t_s)
        times = np.concatenate((t, 0.5 * (t[1:] + t[:-1]), rng.uniform(t[0] - 50.0, t[-1] + 50.0, 200),
                                np.nextafter(t, np.inf), np.nextafter(t, -np.inf), [-np.inf, np.inf]))  # fmt: skip
        for x in times:
            expected = float(np.interp(x, prof.t_s, prof.length_m))
            got = prof.length_at(float(x))
            assert type(got) is float and got == expected, (prof, x, got, expected)
        assert math.isnan(prof.length_at(math.nan))
        np.testing.assert_array_equal(prof.length_at(times), np.interp(times, prof.t_s, prof.length_m))


#: every public name the single-module scenarios/schema.py defined (and the ScenarioError it raised), before it
#: became a package of one module per job
SCHEMA_PUBLIC_NAMES = (
    "SAFE_NAME_PATTERN", "is_safe_name", "check_safe_name", "INERTIA_PRINCIPAL_RANGE_KGM2", "RANGES",
    "MAX_OUTPUT_SAMPLES", "MAX_DURATION_ORBITS", "MAX_RATE_RADPS", "MAX_REVOLUTIONS", "MIN_ORBIT_RADIUS_PER_BOOM_REACH",
    "MAX_DEPLOY_RATE_MPS", "MAX_DRIVE_ACCEL_RADPS2", "MIN_BOOMS", "MAX_BOOMS", "IMPLIED_BOUNDS", "range_table_markdown",
    "OrbitSpec", "HubSpec", "DeploymentProfile", "BoomSpec", "AttitudeSpec", "SCHEMA_KEYS", "NON_PHYSICAL_KEYS",
    "InitialSpec", "OutputSpec", "Scenario", "parse_criteria", "ScenarioError", "CriteriaSpec", "Limit", "METRICS",
)  # fmt: skip


def test_schema_package_re_exports_every_public_name():
    """``scenarios.schema`` is a package of one module per job; every public name of the former single module is
    still importable from ``scenarios.schema`` (and is the object its own module defines, not a copy), and
    ``__all__`` lists exactly those names."""
    import importlib

    import scenarios.schema as schema

    assert sorted(schema.__all__) == sorted(SCHEMA_PUBLIC_NAMES)
    for name in SCHEMA_PUBLIC_NAMES:
        obj = getattr(schema, name)
        home = getattr(obj, "__module__", None)
        if home is not None and home.startswith("scenarios."):
            assert getattr(importlib.import_module(home), name) is obj, name


def test_large_excursion_keys_and_their_deprecated_names():
    """``criteria.large_excursion_angle_deg`` / ``large_excursion_channels`` are the documented keys; the former names
    ``instability_angle_deg`` / ``instability_channels`` are read as deprecated aliases giving the same CriteriaSpec,
    with the same checks (range, positive, channel names), each error naming the key as the file gives it; a table
    giving a key under both names is refused naming the deprecated one. No library scenario, suite or sweep uses the
    deprecated names."""
    from scenarios.criteria import DEFAULT_LARGE_EXCURSION_CHANNELS, DEFAULT_LARGE_EXCURSION_DEG

    default = build().criteria
    assert default.large_excursion_angle_deg == DEFAULT_LARGE_EXCURSION_DEG == 60.0
    assert default.large_excursion_channels == DEFAULT_LARGE_EXCURSION_CHANNELS == ("roll_rad", "yaw_rad")
    new = build(["criteria.large_excursion_angle_deg=30.0", "criteria.large_excursion_channels=['pitch_rad']"])
    old = build(["criteria.instability_angle_deg=30.0", "criteria.instability_channels=['pitch_rad']"])
    assert new.criteria == old.criteria
    assert new.criteria.large_excursion_angle_deg == 30.0 and new.criteria.large_excursion_channels == ("pitch_rad",)
    for name in ("large_excursion", "instability"):
        for value, what in (("0.0", "documented range"), ("-5.0", "documented range"), ("200.0", "documented range")):
            assert what in _refused(f"criteria.{name}_angle_deg", [f"criteria.{name}_angle_deg={value}"])
        for value in ("[]", "['omega_x_radps']", "'roll_rad'"):
            _refused(f"criteria.{name}_channels", [f"criteria.{name}_channels={value}"])
    for key in ("angle_deg=30.0", "channels=['roll_rad']"):
        message = _refused(
            f"criteria.instability_{key.split('=')[0]}",
            [f"criteria.large_excursion_{key}", f"criteria.instability_{key}"],
        )
        assert "not both" in message, message
    for path in library_paths().values():
        assert "instability_" not in path.read_text()
