"""The certification suites exercise every capability (issue 21, part 2b).

``xval certify MODEL`` judges a model's declared capabilities only on the scenarios that require them
(``scenarios.model_interface.required_capabilities``); a capability no scenario of the certification suites
requires would be certified without ever being exercised. These tests hold the proposed default suites
(``PROPOSED_DEFAULT_SUITES``: analytic, paper and capabilities) to covering every capability, the rigid-boom ones on
scenarios whose booms are all rigid and of fixed length (so that a rigid-body model can be certified on them), with
the reference model, against which ``certify`` compares, able to run every one of them.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from reference_model import SPEC as REFERENCE
from scenarios.model_interface import CAPABILITIES, required_capabilities
from scenarios.suites import suite

#: the suites ``xval certify`` should run by default (comparisons/studies/certify.py DEFAULT_SUITES today:
#: analytic, paper); the capabilities suite holds what those two leave unexercised
PROPOSED_DEFAULT_SUITES = ("analytic", "paper", "capabilities")

#: capabilities that no suite exercises, and why (none of them may be declared by the reference model)
UNEXERCISED = {
    "asymmetric_tip_inertia_on_flexible_booms": "no model represents a tip body with J_y != J_z on a boom that "
    "bends (the reference model carries the transverse moment on the tip slope, J_y = J_z only: "
    "docs/reference-model.md, section 9.4), so certification against the reference could not judge a scenario "
    "needing it: it would be not applicable for the reference itself",
}

#: the capabilities a rigid-body model can have (the example rigid_gg declares the first five and two of these)
RIGID_BOOM_CAPABILITIES = frozenset(
    {"rigid_booms", "attachment_offsets", "skew_booms", "tip_masses", "asymmetric_tip_inertia", "eccentric_orbit",
     "gravity_off"}
)  # fmt: skip

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def suite_scenarios():
    """(suite, scenario, required capabilities) of every entry of the proposed default suites, as certify loads
    them (with each entry's overrides)."""
    out = []
    for name in PROPOSED_DEFAULT_SUITES:
        for entry in suite(name):
            sc = entry.load(())
            out.append((name, sc, required_capabilities(sc)))
    return out


def _all_rigid_fixed(sc) -> bool:
    return all(b.rigid and b.profile.is_fixed for b in sc.booms)


def test_every_capability_is_exercised(suite_scenarios):
    """Every capability of CAPABILITIES is required by at least one scenario of the proposed default suites, except
    those in UNEXERCISED (each with its reason), which no scenario of them requires."""
    assert set(UNEXERCISED) <= set(CAPABILITIES)
    required = set().union(*(need for _, _, need in suite_scenarios))
    assert set(CAPABILITIES) - set(UNEXERCISED) <= required, sorted(set(CAPABILITIES) - set(UNEXERCISED) - required)
    assert not required & set(UNEXERCISED)


def test_rigid_boom_capabilities_on_rigid_fixed_scenarios(suite_scenarios):
    """Each rigid-boom capability is required by at least one scenario whose booms are all rigid and of fixed
    length, and that needs nothing a rigid-body model of all the rigid-boom capabilities lacks (no flexible
    booms, no deployment, no hub drive or torque): a rigid-body model declaring it can be certified on it."""
    for cap in sorted(RIGID_BOOM_CAPABILITIES):
        hosts = [
            sc.name
            for _, sc, need in suite_scenarios
            if cap in need and _all_rigid_fixed(sc) and need <= RIGID_BOOM_CAPABILITIES
        ]
        assert hosts, f"{cap}: no all-rigid, fixed-length scenario of {PROPOSED_DEFAULT_SUITES} requires it"


def test_the_example_rigid_model_is_exercised_on_each_capability_it_declares(suite_scenarios, monkeypatch):
    """The example rigid-body model (examples/rigid_gg_model) declares rigid booms, eccentric orbits, gravity off,
    offsets and skew booms: each is required by a scenario it can run (everything the scenario needs it declares),
    so its certification exercises every capability it claims."""
    path = ROOT / "examples" / "rigid_gg_model" / "rigid_gg_model" / "__init__.py"
    spec = importlib.util.spec_from_file_location("rigid_gg_model_for_coverage", path)
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)  # dataclasses look their module up while it executes
    spec.loader.exec_module(module)
    declared = module.SPEC.default_capabilities()
    assert declared <= RIGID_BOOM_CAPABILITIES
    for cap in sorted(declared):
        assert any(cap in need and need <= declared for _, _, need in suite_scenarios), cap


def test_the_reference_model_runs_every_scenario_of_the_suites(suite_scenarios):
    """certify compares with the reference model: it declares everything the proposed default suites need (so
    none of their scenarios is not applicable for the reference itself) and none of the UNEXERCISED capabilities
    (which is why they are unexercised)."""
    for suite_name, sc, _ in suite_scenarios:
        assert not REFERENCE.missing(sc), (suite_name, sc.name, REFERENCE.missing(sc))
    assert set(CAPABILITIES) - REFERENCE.default_capabilities() == set(UNEXERCISED)


def test_flexible_variants_are_exercised(suite_scenarios):
    """Every capability that applies to a bending boom is also required by a scenario with a flexible boom (tip
    bodies on deploying flexible booms, offsets, skew and eccentricity in the six-boom configuration, gravity off on
    the clamped cantilevers): a model's flexible booms are certified with each feature, not only its rigid ones.
    The exceptions: rigid_booms itself, and asymmetric_tip_inertia, whose flexible case is UNEXERCISED."""
    exempt = {"rigid_booms", "asymmetric_tip_inertia", *UNEXERCISED}
    for cap in sorted(set(CAPABILITIES) - exempt):
        hosts = [sc.name for _, sc, need in suite_scenarios if cap in need and "flexible_booms" in need]
        assert hosts, f"{cap}: no scenario with a flexible boom requires it"


def test_capabilities_suite_is_short():
    """The capabilities suite stays cheap enough for certification and CI: no scenario twice, each entry at most a
    few thousand output samples (the whole suite takes ~30 s for both models on 2 cores)."""
    entries = [e.load(()) for e in suite("capabilities")]
    assert len({sc.name for sc in entries}) == len(entries)
    assert all(len(sc.times_s()) <= 5000 for sc in entries)


def test_the_coverage_table_in_docs_models_is_true(suite_scenarios):
    """docs/models.md's table 'capability | exercised by (suite)' names every capability once, and every library
    scenario it names for a capability is in the proposed default suites and requires that capability (the rows of
    several capabilities: each of them)."""
    import re

    from scenarios import library_paths

    text = (ROOT / "docs" / "models.md").read_text()
    table = text.split("| capability | exercised by (suite) |", 1)[1].split("\n\n", 1)[0]
    rows = [line for line in table.splitlines() if line.startswith("| `")]
    named: list[str] = []
    needs = {sc.name: need for _, sc, need in suite_scenarios}
    for row in rows:
        caps_cell, hosts_cell = row.split("|")[1:3]
        caps = re.findall(r"`([a-z_]+)`", caps_cell)
        named += caps
        for name in re.findall(r"`([a-z0-9_]+)`", hosts_cell):
            if name in library_paths():
                assert name in needs, (name, "not in", PROPOSED_DEFAULT_SUITES)
                assert set(caps) <= needs[name], (name, caps)
    assert sorted(named) == sorted(CAPABILITIES)
