"""Anisotropic bending in the Exudyn model: the element ``ObjectBeamGeometricallyExact`` (``exudyn.element =
"beam3d"``, ``exudyn_model/beam3d.py``), docs/exudyn-model.md "Anisotropic bending".

1. The element alone: a clamped uniform cantilever with EI_v = 10 EI_w, its first bending frequency in each plane
   from Exudyn's eigenvalue analysis against the Euler-Bernoulli closed form
   f = 1.8751^2 / (2 pi) sqrt(EI / (rho L^4)), with its convergence in the element count. The element is linear
   (two nodes, SE(3) interpolation, shear deformable): the error is second order in the element length, measured
   7.1e-3, 1.87e-3, 4.7e-4, 1.2e-4 at 4, 8, 16, 32 elements (both planes); the tolerances are those numbers with
   ~30 % margin, and the order is checked (1.7 to 2.4; measured 2.20 in v, 2.04 in w from 16 to 32 elements).
   Shear stiffness GA = EA = 1e5 N (the model's default EA)
   and rotary inertia rho r^2 shift the frequencies by ~EI / (GA L^2) ~ 1e-5 and ~(r/L)^2 (below 3e-4 for
   r = 0.1 m, the option's default, tested); torsion (GJ) does not enter the linear bending modes.
2. ``ObjectANCFBeam`` (the other 3D element with a full section) is not usable in 1.13.6: its mass matrix is not
   positive definite (the eigenvalue analysis refuses it), kept as evidence for the choice.
3. The model: a spinning four-boom spacecraft, fixed 10 m booms with EI_v = 10 EI_w, initial tip deflections in
   both planes, gravity off, 100 s: Exudyn (beam3d) and the reference model agree on the tip frequencies of both
   planes (tolerance 3e-3: the 8-element discretisation error 1.9e-3 of part 1 plus the rotary inertia's ~2e-4)
   and on the hub's spin (mean rate to 1e-4, its oscillation's range to 3 %).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("exudyn")

import scenarios  # noqa: E402
from exudyn_model.beam3d import beam_section  # noqa: E402

pytestmark = pytest.mark.exudyn

RHO, L, EI_W = 0.023024, 10.0, 7.85
EI_V = 10.0 * EI_W
BETA1 = 1.8751040687119611


def closed_form_hz(EI: float) -> float:
    return BETA1**2 / (2.0 * np.pi) * np.sqrt(EI / (RHO * L**4))


def cantilever_first_modes(n_elements: int, radius_of_gyration_m: float = 0.01) -> tuple[float, float]:
    """First bending frequency [Hz] in v (local y) and in w (local z) of the clamped cantilever.

    With EI_v = 10 EI_w the two lowest frequencies are w1 and v1 = sqrt(10) w1 (w2 = 6.27 w1 comes next; torsion,
    shear and axial modes are far above); the eigenvectors are not returned for constrained coordinates, so the
    order identifies them (a mix-up would fail the closed-form checks by a factor ~3)."""
    import exudyn as exu
    import exudyn.itemInterface as ii

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    sec = beam_section(RHO, 1e5, 1e5, EI_V, EI_V, EI_W, RHO * radius_of_gyration_m**2)
    le = L / n_elements
    nodes = [
        mbs.AddNode(ii.NodeRigidBodyRotVecLG(referenceCoordinates=[k * le, 0.0, 0.0, 0.0, 0.0, 0.0]))
        for k in range(n_elements + 1)
    ]
    for k in range(n_elements):
        mbs.AddObject(ii.ObjectBeamGeometricallyExact(nodeNumbers=[nodes[k], nodes[k + 1]], length=le, sectionData=sec))
    mbs.Assemble()
    # clamp: the root node's six coordinates are removed from the eigenvalue problem
    f, _ = mbs.ComputeODE2Eigenvalues(constrainedCoordinates=list(range(6)), convert2Frequencies=True)
    f = np.sort(np.asarray(f))
    return float(f[1]), float(f[0])


def test_beam3d_cantilever_frequencies_in_both_planes_converge():
    errors = {}
    for n in (4, 8, 16, 32):
        fv, fw = cantilever_first_modes(n)
        errors[n] = (fv / closed_form_hz(EI_V) - 1.0, fw / closed_form_hz(EI_W) - 1.0)
    bounds = {4: 9e-3, 8: 2.5e-3, 16: 6.5e-4, 32: 1.6e-4}
    for n, (ev, ew) in errors.items():
        assert 0.0 < ev < bounds[n] and 0.0 < ew < bounds[n], (n, ev, ew)
    order_v = np.log2(errors[16][0] / errors[32][0])
    order_w = np.log2(errors[16][1] / errors[32][1])
    assert 1.7 < order_v < 2.4 and 1.7 < order_w < 2.4, (order_v, order_w)  # measured 2.20, 2.04
    # the anisotropy itself: the two planes' frequencies stand in the ratio sqrt(EI_v / EI_w)
    fv, fw = cantilever_first_modes(32)
    assert fv / fw == pytest.approx(np.sqrt(10.0), rel=2e-4)


def test_beam3d_rotary_inertia_of_the_default_radius_is_small():
    """The option's default radius of gyration (0.1 m) against a physical 1 cm: the first frequencies move by less
    than 3e-4 (rotary inertia lowers them by ~(r/L)^2)."""
    for a, b in zip(cantilever_first_modes(16, 0.1), cantilever_first_modes(16, 0.01), strict=True):
        assert -3e-4 < a / b - 1.0 < 0.0


def test_ancf_beam_mass_matrix_is_not_positive_definite():
    """Why not ObjectANCFBeam: Exudyn 1.13.6 flags it as under development, and its mass matrix (with the same
    section data, NodePointSlope23 nodes) is not positive definite, so no eigenvalue analysis (nor a usable
    dynamic model) is possible. If this test fails, the element has been completed: re-evaluate it."""
    import exudyn as exu
    import exudyn.itemInterface as ii

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    sec = beam_section(RHO, 1e5, 1e5, EI_V, EI_V, EI_W, RHO * 1e-4)
    n = 8
    le = L / n
    nodes = [
        mbs.AddNode(ii.NodePointSlope23(referenceCoordinates=[k * le, 0, 0, 0, 1, 0, 0, 0, 1])) for k in range(n + 1)
    ]
    for k in range(n):
        mbs.AddObject(ii.ObjectANCFBeam(nodeNumbers=[nodes[k], nodes[k + 1]], length=le, sectionData=sec))
    mbs.Assemble()
    with pytest.raises(Exception, match="not positive definite"):
        mbs.ComputeODE2Eigenvalues(constrainedCoordinates=list(range(9)), convert2Frequencies=True)


FOUR_BOOMS = [
    "orbit.gravity=false",
    "booms.*.length_start_m=10.0",
    "booms.*.length_final_m=10.0",
    f"booms.*.bending_stiffness_v_Nm2={EI_V}",
    f"booms.*.bending_stiffness_w_Nm2={EI_W}",
    "booms.1.tip_v_initial_fraction=0.01",
    "booms.1.tip_w_initial_fraction=0.005",
    "booms.2.tip_w_initial_fraction=-0.005",
    "output.duration_s=100.0",
    "output.step_s=0.25",
    'exudyn.element="beam3d"',
]


@pytest.mark.slow
def test_four_boom_spinning_anisotropic_agrees_with_reference_model(sinusoid_fit):
    import exudyn_model
    import reference_model

    sc = scenarios.load("spin_deploy_flexible", FOUR_BOOMS)
    de = exudyn_model.simulate(sc)
    dr = reference_model.simulate(sc)
    t = de.t_s.to_numpy()
    freq = {}
    for col in ("boom1_tip_v_m", "boom1_tip_w_m", "boom2_tip_w_m"):
        fe = sinusoid_fit(t, de[col].to_numpy(), 1)[0]
        fr = sinusoid_fit(t, dr[col].to_numpy(), 1)[0]
        freq[col] = (fe, fr)
        assert fe == pytest.approx(fr, rel=3e-3), col
    # the two planes are really different: v about sqrt(10) times faster than w (spin stiffening aside)
    assert freq["boom1_tip_v_m"][1] / freq["boom1_tip_w_m"][1] > 2.5
    wz_e, wz_r = de.omega_z_radps.to_numpy(), dr.omega_z_radps.to_numpy()
    assert wz_e.mean() == pytest.approx(wz_r.mean(), rel=1e-4)
    assert np.ptp(wz_e) == pytest.approx(np.ptp(wz_r), rel=3e-2)


def test_beam3d_refuses_what_it_does_not_model():
    """A deploying boom, gravity, a tip body, a boom with a property distribution or a commanded hub torque with
    element = beam3d: refused before t = 0, naming the field."""
    import exudyn_model

    base = ["booms.*.bending_stiffness_v_Nm2=78.5", "booms.*.bending_stiffness_w_Nm2=7.85", 'exudyn.element="beam3d"']
    cases = {
        r"booms\[1\]\.deploy_rate_mps": ["orbit.gravity=false"],
        r"orbit\.gravity": ["booms.*.length_start_m=10.0", "booms.*.length_final_m=10.0"],
    }
    fixed = ["orbit.gravity=false", "booms.*.length_start_m=10.0", "booms.*.length_final_m=10.0"]
    cases[r"booms\[1\]\.tip_mass_kg"] = [*fixed, "booms.1.tip_mass_kg=0.5"]
    cases[r"booms\[2\]\.distribution"] = [*fixed, "booms.2.taper.density_tip_kgpm=0.03",
                                            "booms.2.taper.density_root_kgpm=0.02"]  # fmt: skip
    cases[r"hub_torque"] = [*fixed, "hub_torque.t_s=[0.0, 10.0]", "hub_torque.torque_x_Nm=[0.0, 0.0]",
                            "hub_torque.torque_y_Nm=[0.0, 0.0]", "hub_torque.torque_z_Nm=[1.0, 0.0]"]  # fmt: skip
    for key, extra in cases.items():
        sc = scenarios.load("spin_deploy_flexible", base + extra)
        with pytest.raises(exudyn_model.ExudynModelError, match=key) as info:
            exudyn_model.simulate(sc)
        assert info.value.t_s is None


def test_xval_validate_judges_the_beam3d_path(tmp_path, capsys):
    """With the options-dependent capabilities of the contract, `xval validate analytic_cantilever_anisotropic --set
    exudyn.element=beam3d` compares Exudyn's beam3d path with the reference model instead of calling it not applicable
    (before, the static capabilities lacked anisotropic_bending, so no validation could judge it). The tips' frequency
    and peak checks pass (measured within 1.7e-3; the 8-element error of the element); H fails, the known output
    approximation of the beam3d rows (docs/exudyn-model.md, "Anisotropic bending"): the test pins both, so a change
    to either is seen."""
    from comparisons.cli import main

    rc = main(["validate", "analytic_cantilever_anisotropic", "--models", "reference,exudyn", "--out", str(tmp_path),
               "--set", "exudyn.element=beam3d", "--no-plots", "--no-recording", "--quiet"])  # fmt: skip
    result = json.loads((tmp_path / "metrics.json").read_text())["scenarios"]["analytic_cantilever_anisotropic"]
    assert result["verdict"] == "fail" and rc == 1, result["error"]
    status = {(c["channel"], c["metric"]): c["status"] for c in result["checks"]}
    tips = {k: v for k, v in status.items() if k[0].startswith("boom1_tip_")}
    assert tips and all(v == "passed" for v in tips.values()), tips
    failed = {k for k, v in status.items() if v == "failed"}
    assert failed and all(channel.startswith("H_") for channel, _ in failed), failed
