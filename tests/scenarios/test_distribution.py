"""Boom properties along the material (``scenarios/distribution.py``): reading, evaluation, exact integrals.

The models' variable-property physics is tested in their own files (tests/reference/test_reference_distribution.py,
tests/exudyn/test_exudyn_distribution.py); here the problem statement: what a ``[booms.distribution]`` or
``[booms.taper]`` table means, and that bad tables are refused naming the key.
"""

from __future__ import annotations

import copy
import tomllib

import numpy as np
import pytest
from scipy.integrate import quad

from comparisons.cli import main
from scenarios import library_paths
from scenarios.distribution import MaterialDistribution
from scenarios.model_interface import required_capabilities
from scenarios.schema import Scenario
from scenarios.tables import ScenarioError

BASE = "analytic_cantilever_modes"  # one 10 m boom


@pytest.fixture
def raw() -> dict:
    return tomllib.loads(library_paths()[BASE].read_text())


def boom_with(raw: dict, **tables) -> Scenario:
    data = copy.deepcopy(raw)
    b = data["booms"][0]
    for key in [k for k in tables if k.startswith("drop_")]:
        b.pop(tables.pop(key), None)
    b.update(tables)
    return Scenario.from_dict(data)


STEPPED = {"material_coordinate_m": [0.0, 4.0, 4.0, 10.0], "density_kgpm": [0.05, 0.05, 0.02, 0.02]}


def test_stepped_density_is_right_continuous_and_its_mass_exact(raw):
    """A step at sigma = 4 m: 0.05 kg/m outboard (sigma < 4), 0.02 kg/m from the step on (the root side's value at
    the station, docs/scenarios.md). Mass 0.05 * 4 + 0.02 * 6 = 0.32 kg exactly (to round-off); the boom-level
    density is the length-average 0.032 kg/m and the scenario needs ``varying_properties``."""
    sc = boom_with(raw, drop_a="density_kgpm", distribution=STEPPED)
    b = sc.booms[0]
    np.testing.assert_allclose(b.property_at([0.0, 3.999, 4.0, 7.0, 10.0], "density_kgpm"),
                               [0.05, 0.05, 0.02, 0.02, 0.02], rtol=0, atol=1e-15)  # fmt: skip
    assert b.material_mass_kg(0.0, 10.0) == pytest.approx(0.32, rel=1e-14)
    assert b.material_mass_kg(0.0, 5.0) == pytest.approx(0.22, rel=1e-14)  # the deployed part at L = 5 m
    assert b.density_kgpm == pytest.approx(0.032, rel=1e-14)
    assert b.total_mass_kg == pytest.approx(0.32, rel=1e-14)
    np.testing.assert_allclose(b.property_at([0.0, 10.0], "bending_stiffness_v_Nm2"), [7.85, 7.85])  # uniform EI
    assert "varying_properties" in required_capabilities(sc)
    assert "anisotropic_bending" not in required_capabilities(sc)


def test_taper_is_the_two_station_distribution(raw):
    """``[booms.taper]`` is the linear two-station distribution from the material tip (sigma = 0) to the root
    (sigma = length_final_m): rho = 0.05 - 0.003 sigma; mass 0.35 kg, first moment int rho sigma = 1.5 kg m,
    second 0.05 * 1000 / 3 - 0.003 * 2500 (closed forms of the polynomial)."""
    sc = boom_with(raw, drop_a="density_kgpm", drop_b="bending_stiffness_Nm2",
                   taper={"density_tip_kgpm": 0.05, "density_root_kgpm": 0.02,
                          "bending_stiffness_tip_Nm2": 1.0, "bending_stiffness_root_Nm2": 2.0})  # fmt: skip
    b = sc.booms[0]
    assert b.distribution == MaterialDistribution((0.0, 10.0), (0.05, 0.02), (1.0, 2.0), (1.0, 2.0))
    assert b.material_mass_kg(0.0, 10.0) == pytest.approx(0.35, rel=1e-14)
    assert b.material_moment_kgm(0.0, 10.0, 1) == pytest.approx(1.5, rel=1e-14)
    assert b.material_moment_kgm(0.0, 10.0, 2) == pytest.approx(0.05 * 1000 / 3 - 0.003 * 2500, rel=1e-14)
    np.testing.assert_allclose(b.property_at(2.5, "bending_stiffness_w_Nm2"), 1.25, rtol=1e-15)


@pytest.mark.parametrize("power", [0, 1, 2, 3])
def test_integrals_are_exact_against_adaptive_quadrature(power):
    """``integral`` (exact piece by piece) against scipy's adaptive quadrature split at the stations, over random
    sub-ranges of a random distribution with steps; quad's own error estimate is < 1e-12 relative, so 1e-10."""
    rng = np.random.default_rng(7)
    inner = np.sort(rng.uniform(0.0, 30.0, 6))
    sigma = np.concatenate(([0.0], inner[:3], inner[2:3], inner[3:], [30.0]))  # inner[2] repeated: a step
    rho = rng.uniform(0.01, 1.0, len(sigma))
    d = MaterialDistribution(tuple(sigma), tuple(rho), tuple(rho), tuple(rho))
    for lo, hi in [(0.0, 30.0), (1.7, 22.3), (inner[2], 29.0), (5.0, 5.0)]:
        exact = d.integral("density_kgpm", lo, hi, power)
        f = lambda s: float(d.at(s, "density_kgpm")) * s**power  # noqa: E731
        pts = [s for s in sigma if lo < s < hi]
        numeric = quad(f, lo, hi, points=pts or None, limit=200, epsabs=0.0, epsrel=1e-13)[0] if hi > lo else 0.0
        assert exact == pytest.approx(numeric, rel=1e-10, abs=1e-14)
    assert d.steps_m == (inner[2],)


def test_anisotropic_distribution_requires_the_capability(raw):
    """Distinct v and w stiffness lists need ``anisotropic_bending`` even where their averages agree."""
    sc = boom_with(raw, drop_a="bending_stiffness_Nm2",
                   distribution={"material_coordinate_m": [0.0, 10.0], "bending_stiffness_v_Nm2": [1.0, 3.0],
                                 "bending_stiffness_w_Nm2": [3.0, 1.0]})  # fmt: skip
    assert sc.booms[0].bending_stiffness_v_Nm2 == sc.booms[0].bending_stiffness_w_Nm2 == pytest.approx(2.0)
    assert "anisotropic_bending" in required_capabilities(sc)


@pytest.mark.parametrize(
    ("tables", "needle"),
    [
        ({"distribution": {"material_coordinate_m": [0.0, 4.0, 4.0, 4.0, 10.0], "density_kgpm": [1] * 5}},
         "material_coordinate_m: a station appears at most twice"),
        ({"distribution": {"material_coordinate_m": [0.0, 11.0], "density_kgpm": [1, 1]}},
         "material_coordinate_m: must end at length_final_m"),
        ({"distribution": {"material_coordinate_m": [0.5, 10.0], "density_kgpm": [1, 1]}},
         "material_coordinate_m: must start at 0"),
        ({"distribution": {"material_coordinate_m": [0.0, 6.0, 5.0, 10.0], "density_kgpm": [1] * 4}},
         "material_coordinate_m: stations must not decrease"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0, 10.0], "density_kgpm": [1] * 3}},
         "a step cannot sit at an end"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0], "density_kgpm": [1, 1, 1]}},
         "distribution.density_kgpm: must have as many entries"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0]}}, "lists at least one property"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0], "density_kgpm": [1, float("nan")]}},
         "distribution.density_kgpm: must be finite"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0], "density_kgpm": [1, -1]}},
         "distribution.density_kgpm: -1 is outside the documented range"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0], "density_kgpm": [1, 1], "rho": 1}},
         "distribution.rho: unknown key"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0], "density_kgpm": [1, 1]},
          "taper": {"density_tip_kgpm": 1, "density_root_kgpm": 1}}, "taper: give either"),
        ({"distribution": {"material_coordinate_m": [0.0, 10.0], "bending_stiffness_Nm2": [1, 1]}},
         "booms[1].bending_stiffness_Nm2: given both at the boom level"),
        ({"taper": {"density_tip_kgpm": 1.0}}, "taper.density_root_kgpm: required"),
        ({"taper": {}}, "a taper gives at least one property"),
    ],
)  # fmt: skip
def test_bad_tables_are_refused_naming_the_key(raw, tables, needle):
    """Each malformed table is a ScenarioError whose message names the key (and no other exception type)."""
    keep_density = "density_kgpm" not in str(tables.get("distribution", {})) and "density" not in str(
        tables.get("taper", {})
    )
    if not keep_density:
        tables = {**tables, "drop_a": "density_kgpm"}
    with pytest.raises(ScenarioError) as err:
        boom_with(raw, **tables)
    assert needle in str(err.value), err.value


def test_a_bad_distribution_exits_2_from_the_cli(capsys, tmp_path, raw):
    """Through ``xval show``: a distribution with too few entries exits 2 with one ``error:`` line naming the key."""
    path = tmp_path / "tapered.toml"
    text = library_paths()[BASE].read_text().replace("density_kgpm = 0.023024\n", "")
    text = text.replace("[initial]", "[booms.distribution]\nmaterial_coordinate_m = [0.0, 10.0]\n"
                        "density_kgpm = [0.03]\n\n[initial]")  # fmt: skip
    path.write_text(text)
    rc = main(["show", str(path)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ") and "booms[1].distribution.density_kgpm" in err, err
    assert "Traceback" not in err


def test_overrides_reach_the_property_tables():
    """``--set booms.1.taper.density_tip_kgpm=...`` sets a key of the boom's taper table and drops the boom-level
    density (a property is given once), so a sweep can vary a taper; a deeper or unknown sub-table is refused."""
    from scenarios.library import load

    sc = load(BASE, ["booms.1.taper.density_tip_kgpm=0.05", "booms.1.taper.density_root_kgpm=0.02"])
    assert sc.booms[0].distribution is not None
    assert sc.booms[0].total_mass_kg == pytest.approx(0.35, rel=1e-14)
    for bad in ("booms.1.tapers.density_tip_kgpm=0.05", "booms.1.taper.x.y=1"):
        with pytest.raises(ScenarioError, match="boom keys take the form"):
            load(BASE, [bad])
