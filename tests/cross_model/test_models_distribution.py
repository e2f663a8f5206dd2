"""Both models on a deploying boom whose properties vary along its material (issue 13 item 1, cross-model half).

``spin_deploy_tapered_booms``: the four-boom spinning satellite of Fig. 9 with every boom tapered along its
material (2x density, 4x EI at the material root) and boom 1 carrying a harness step that leaves the canister at
150 s. The reference model integrates the modal integrals over rho(sigma), EI(sigma) (docs/reference-model.md
section 10); the Exudyn model gives each ANCF element the material it holds (docs/exudyn-model.md, "Properties along
the material"). Neither shares code with the other (import-linter contract), so their agreement is evidence that
both read the material coordinate the same way and carry it out through the exit.

The test is also the negative control: the same Exudyn model with every distribution reversed (the material
coordinate read from the root instead of the tip, docs/conventions.md "Material coordinate of a deploying boom")
must fail the same criteria. A verdict that passed it could not tell the two readings apart.
"""

from __future__ import annotations

import pytest

from comparisons.judge import compare_frames
from reference_model import simulate as simulate_reference
from scenarios import load

pytestmark = [pytest.mark.exudyn, pytest.mark.slow]

NAME = "spin_deploy_tapered_booms"


def _reversed_material_overrides() -> list[str]:
    """Overrides that turn every boom of NAME end for end along its material: the tip's values at the root."""
    sc = load(NAME)
    sets = []
    for k, boom in enumerate(sc.booms, start=1):
        d = boom.distribution
        assert d is not None, boom.name
        total = d.sigma_m[-1]
        sigma = [total - s for s in reversed(d.sigma_m)]
        key = f"booms.{k}.distribution"
        sets += [
            f"{key}.material_coordinate_m={sigma}",
            f"{key}.density_kgpm={list(reversed(d.density_kgpm))}",
            f"{key}.bending_stiffness_Nm2={list(reversed(d.bending_stiffness_v_Nm2))}",
        ]
    return sets


@pytest.fixture(scope="module")
def runs():
    pytest.importorskip("exudyn")
    from exudyn_model import simulate as simulate_exudyn

    sc = load(NAME)
    flipped = load(NAME, tuple(_reversed_material_overrides()))
    return sc, simulate_reference(sc), simulate_exudyn(sc), simulate_exudyn(flipped)


def test_models_agree_on_deploying_tapered_booms(runs, tmp_path):
    """Reference (4 modes per direction) against Exudyn (defaults) through the comparison machinery of `xval
    validate`: the scenario's own criteria, set from this measurement (2026-12-19, both at defaults): tips
    max |difference| / peak 3.0 % (booms 1, 3) and 7.2 % (booms 2, 4; limit 10 %), peaks 0.66 % and 1.8 % (limit
    4 %), omega_z 6.7e-5 rad/s (limit 2e-4). Most of it is Exudyn's time step: its own run at a 4x finer step
    moves the short booms' tips by 7.5 % (max |difference| / peak) and brings them to 5.0 % of the reference (8
    modes); the reference's 4 against 8 modes: 1.2 %."""
    sc, ref, exu, _ = runs
    result = compare_frames(sc, ref, exu, tmp_path, recording=False, plots=False)
    assert result.verdict == "pass", [c for c in result.checks if c["status"] != "passed"]


def test_reversed_material_fails_the_same_criteria(runs, tmp_path):
    """The Exudyn model with the material coordinate read from the wrong end (reversed distributions) fails
    against the reference: measured tips 1.6 and 3.1 max |difference| / peak (limit 0.10), omega_z 1.0e-2 rad/s
    (limit 2e-4), so the criteria tell the readings apart with a factor > 15 to spare. (Run as the scenario it
    reverses, alignment refuses the pair outright: its problem hash differs; here it carries the right one, as the
    output of a model with this bug would.)"""
    sc, ref, exu, flipped = runs
    # as a model with this bug would write it: the scenario's own problem hash (else alignment refuses the pair)
    flipped = flipped.copy()
    flipped.attrs["problem_hash"] = exu.attrs["problem_hash"]
    result = compare_frames(sc, ref, flipped, tmp_path, recording=False, plots=False)
    assert result.verdict == "fail"
    failed = {c["channel"] for c in result.checks if c["status"] == "failed"}
    assert {"boom1_tip_v_m", "boom2_tip_v_m", "omega_z_radps"} <= failed, failed
