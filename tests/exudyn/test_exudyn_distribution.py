"""Exudyn booms with properties along the material (``[booms.distribution]`` / ``[booms.taper]``, issue 13 item 1).

Each ANCF cable element gets the properties of the material it holds (``exudyn_model/material.py``): mass per
length = exact mass of its material / its length, EI = the length-average of EI over its material; the growing root
element's are updated every step, a split's children take their own material's (docs/exudyn-model.md, "Properties
along the material"). Validated here against:

* an independent truth: a fine cubic-Hermite finite-element eigen-solver of a clamped-free beam with variable
  rho(x), EI(x) written in this file (exact element integrals of the piecewise-linear properties, 240 elements,
  scipy.linalg.eigh), itself checked against the uniform closed form beta_n L = 1.8751, 4.6941;
* the exact mass and moments of the material (``BoomSpec.material_moment_kgm``) for the model's mass and inertia;
* the conservation of angular momentum of a deploying tapered / stepped boom, gravity off, with and without the
  momentum projection;
* the uniform model, for a uniform boom given as a distribution.
"""

from __future__ import annotations

import copy
import tomllib

import numpy as np
import pytest
import scipy.linalg

pytest.importorskip("exudyn")

from oracles.exudyn_held_hub import held_hub_system  # noqa: E402

from exudyn_model.hub import Deployment, deployment_at, hub_mass_properties  # noqa: E402
from exudyn_model.initial import initial_state as exudyn_initial_state  # noqa: E402
from exudyn_model.momentum import add_rigid_velocity, momentum  # noqa: E402
from exudyn_model.options import options_of  # noqa: E402
from exudyn_model.plan import ExudynPlan  # noqa: E402
from exudyn_model.system import ExudynSystem  # noqa: E402
from scenarios import library_paths  # noqa: E402
from scenarios.schema import BoomSpec, Scenario  # noqa: E402

pytestmark = pytest.mark.exudyn

BETA = (1.8751040687, 4.6940911330)
L10 = 10.0
#: a step at sigma = 4 m (6 m from the clamp): heavy, flexible outboard; light, stiff inboard
STEPPED = {
    "material_coordinate_m": [0.0, 4.0, 4.0, L10],
    "density_kgpm": [0.04, 0.04, 0.02, 0.02],
    "bending_stiffness_Nm2": [4.0, 4.0, 12.0, 12.0],
}
#: a linear taper, tip to root: the root 3x stiffer, the tip 2x heavier
TAPER = {
    "density_tip_kgpm": 0.04,
    "density_root_kgpm": 0.02,
    "bending_stiffness_tip_Nm2": 4.0,
    "bending_stiffness_root_Nm2": 12.0,
}


def _raw(name: str) -> dict:
    return tomllib.loads(library_paths()[name].read_text())


def _with_properties(data: dict, boom: dict, table: dict | None, kind: str) -> None:
    """Replace the boom's uniform density and EI by a ``distribution`` or ``taper`` table (in place)."""
    if table is None:
        return
    for k in ("density_kgpm", "bending_stiffness_Nm2"):
        boom.pop(k, None)
    boom[kind] = copy.deepcopy(table)


def cantilever(elements: int, table: dict | None, kind: str = "distribution") -> Scenario:
    """analytic_cantilever_modes (10 m, hub 1e9 kg / 1e12 kg m^2, gravity off) with the boom's properties given by
    ``table``, straight, ``elements`` equal elements."""
    data = _raw("analytic_cantilever_modes")
    b = data["booms"][0]
    b["tip_v_initial_fraction"] = 0.0
    b["tip_w_initial_fraction"] = 0.0
    _with_properties(data, b, table, kind)
    data.setdefault("exudyn", {})["elements_per_boom"] = elements
    return Scenario.from_dict(data)


# ---------------------------------------------------------------------------------------------------------- truth
def truth_frequencies(spec: BoomSpec, n_el: int = 240, n_modes: int = 2) -> np.ndarray:
    """Clamped-free bending frequencies [rad/s] of a beam of length ``spec.length_final_m`` whose properties are
    the material's, rho(sigma), EI(sigma) with sigma = L - x (x from the clamp), by cubic Hermite finite elements.

    Independent of the Exudyn model: its own shape functions, and element matrices integrated with 6 Gauss points
    per sub-interval between the distribution's stations (exact for the piecewise-linear properties times the
    degree-6 mass and degree-2 stiffness integrands, so a step inside an element is integrated exactly too).
    """
    L = spec.length_final_m
    x_nodes = np.linspace(0.0, L, n_el + 1)
    breaks = [] if spec.distribution is None else [L - s for s in spec.distribution.breakpoints_m]
    xg, wg = np.polynomial.legendre.leggauss(6)
    ndof = 2 * (n_el + 1)
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    Ke_all: list[np.ndarray] = []
    Me_all: list[np.ndarray] = []
    for e in range(n_el):
        x0, x1 = x_nodes[e], x_nodes[e + 1]
        h = x1 - x0
        cuts = sorted({x0, x1} | {x for x in breaks if x0 < x < x1})
        Ke = np.zeros((4, 4))
        Me = np.zeros((4, 4))
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            x = a + 0.5 * (b - a) * (xg + 1.0)
            w = 0.5 * (b - a) * wg
            xi = (x - x0) / h
            N = np.stack((1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
                          h * (-(xi**2) + xi**3)), axis=-1)  # fmt: skip
            B = np.stack((-6 + 12 * xi, h * (-4 + 6 * xi), 6 - 12 * xi, h * (-2 + 6 * xi)), axis=-1) / h**2
            sig = np.clip(L - x, 0.0, L)
            rho = spec.property_at(sig, "density_kgpm")
            EI = spec.property_at(sig, "bending_stiffness_v_Nm2")
            Me += np.einsum("g,g,gi,gj->ij", w, rho, N, N)
            Ke += np.einsum("g,g,gi,gj->ij", w, EI, B, B)
        d = slice(2 * e, 2 * e + 4)
        K[d, d] += Ke
        M[d, d] += Me
        Ke_all.append(Ke)
        Me_all.append(Me)
    # the lowest eigenvalues of K x = lam M x lose ~eps cond(K) ~ eps n^4 of their accuracy (measured 6e-4 at
    # 480 elements); the largest of M x = mu K x (mu = 1/lam) are better (7e-8 at 240 elements), and the Rayleigh
    # quotient of their eigenvectors summed element by element (energies >= 0: no cancellation) removes the rest
    m = ndof - 2
    _, X = scipy.linalg.eigh(M[2:, 2:], K[2:, 2:], subset_by_index=[m - n_modes, m - 1])
    out = []
    for x in X[:, ::-1].T:
        xf = np.concatenate(([0.0, 0.0], x))
        num = sum(xf[2 * e : 2 * e + 4] @ Ke_all[e] @ xf[2 * e : 2 * e + 4] for e in range(n_el))
        den = sum(xf[2 * e : 2 * e + 4] @ Me_all[e] @ xf[2 * e : 2 * e + 4] for e in range(n_el))
        out.append(np.sqrt(num / den))
    return np.array(out)


def test_truth_solver_reproduces_uniform_closed_form():
    """The truth solver on the uniform 10 m boom: omega_n = (beta_n L)^2 sqrt(EI / rho) / L^2 with beta L = 1.8751,
    4.6941. 240 cubic elements: the discretisation error is ~(l/L)^4 ~ 1e-10; the eigen-solve's round-off (eps n^4
    in the lowest eigenvalues of a dense solve, 7e-8 here) is removed by the element-wise Rayleigh quotient
    (measured 6.6e-11 and 9.0e-11, the closed form's 11 digits); tolerance 1e-9, below the smallest Exudyn error
    compared with it (1.4e-7)."""
    b = cantilever(8, None).booms[0]
    c = np.sqrt(b.bending_stiffness_v_Nm2 / b.density_kgpm) / L10**2
    np.testing.assert_allclose(truth_frequencies(b), [BETA[0] ** 2 * c, BETA[1] ** 2 * c], rtol=1e-9)


# ---------------------------------------------------------------------------------------------------------- Exudyn


def exudyn_frequencies(sc: Scenario) -> np.ndarray:
    """Bending frequencies [rad/s] of the Exudyn model's boom on its hub held fixed (tests/exudyn/test_exudyn_clamp.py):
    the constrained eigenvalues, each frequency twice (bending in y_i and z_i), null modes dropped."""
    _, system = held_hub_system(sc)
    mbs = system.mbs
    mbs.Assemble()
    omega2, _ = mbs.ComputeODE2Eigenvalues(useAbsoluteValues=True)
    omega = np.sqrt(np.sort(np.abs(np.asarray(omega2))))
    return omega[omega > 1e-3]


def _slope(x: list[float], err: list[float]) -> float:
    return float(np.polyfit(np.log(x), np.log(err), 1)[0])


def frequency_errors(table: dict, kind: str, elements: list[int]) -> np.ndarray:
    """Relative errors (len(elements), 2) of the Exudyn model's first two frequencies against the truth."""
    truth = truth_frequencies(cantilever(8, table, kind).booms[0])
    out = []
    for n in elements:
        w = exudyn_frequencies(cantilever(n, table, kind))
        out.append([abs(w[0] - truth[0]) / truth[0], abs(w[2] - truth[1]) / truth[1]])
    return np.array(out)


@pytest.mark.parametrize(
    ("table", "kind", "max_err_16", "measured"),
    [
        (STEPPED, "distribution", (1e-6, 2e-5), "7.9e-5, 7.3e-6, 3.6e-7 (mode 1); 7.2e-4, 2.2e-4, 8.7e-6 (mode 2)"),
        (TAPER, "taper", (5e-7, 2e-5), "2.5e-5, 2.0e-6, 1.4e-7 (mode 1); 8.5e-4, 7.8e-5, 5.4e-6 (mode 2)"),
    ],
    ids=["stepped", "tapered"],
)
def test_frequencies_converge_to_the_truth(table, kind, max_err_16, measured):
    """First two clamped-free frequencies of the Exudyn model (hub held fixed) for a stepped and a linearly tapered
    10 m boom against the truth solver, 4, 8 and 16 elements: the errors fall at every refinement with a fitted
    log-log slope above 3 (the consistent cubic element's rate is 4: the uniform beam's errors are 3.3e-5, 2.1e-6,
    1.3e-7 for mode 1), and 16 elements are within ``max_err_16`` (measured ``measured``; 32 elements: 1e-8 and
    6e-7). The step sits on a material node (``material.material_nodes``), so every element's properties are
    linear; each element's mass and stiffness matrices are the consistent ones of its material (cable with the
    means + ObjectGenericODE2 with the rest)."""
    ns = [4, 8, 16]
    err = frequency_errors(table, kind, ns)
    for k in range(2):
        assert np.all(np.diff(err[:, k]) < 0), err
        assert -_slope(ns, err[:, k]) > 3.0, err
        assert err[-1, k] < max_err_16[k], err


def test_a_step_inside_elements_converges_at_first_order(monkeypatch):
    """Why steps are material nodes: with the alignment switched off (``material_nodes`` -> None: the plain
    multiples of l_e = 2.5, 1.25, 0.625, 0.3125 m, none at the step's sigma = 4 m) the stepped boom's frequencies
    are off by 6.3e-4, 6.1e-3, 2.3e-3, 5.4e-4 (mode 1) and 2.8e-3, 2.9e-2, 1.1e-2, 1.9e-3 (mode 2) with 4, 8, 16,
    32 elements: the cubic element cannot bend with the curvature jump of a stiffness step inside it (nor integrate
    the step with its Gauss points), so the error is first order in l_e and depends on where in the element the
    step falls (not even monotone). Asserted: 8 and 16 elements more than 100x the aligned mesh's error
    (test_frequencies_converge_to_the_truth: 7.3e-6 and 3.6e-7)."""
    import exudyn_model.mesh as mesh_module

    monkeypatch.setattr(mesh_module, "material_nodes", lambda spec, le: None)
    err = frequency_errors(STEPPED, "distribution", [8, 16])
    assert err[0, 0] > 100 * 7.3e-6 and err[1, 0] > 100 * 3.6e-7, err


def test_static_tip_load_on_a_tapered_boom():
    """Static tip force on the tapered cantilever, hub rotated (20, 30, 40) deg and held: the tip deflection is
    delta = F int_0^L (L - x)^2 / EI(x) dx (unit-load method; EI(x) linear from 12 N m^2 at the clamp to 4 N m^2 at
    the tip, the integral by quadrature to 1e-12). Relative error measured -6.9e-5, -5.8e-6, -1.4e-6 with 4, 8,
    16 elements (cubic elements are not exact for a linear EI; the floor ~1e-6 is the geometric nonlinearity at
    delta / L = 1e-3); 8 elements asserted to 2e-5. It checks the stiffness matrices' force on the reference
    coordinates (``forceVector = -dK q_ref``) in a rotated frame."""
    import exudyn as exu
    import exudyn.itemInterface as ii
    from scipy.integrate import quad

    data = _raw("analytic_cantilever_modes")
    b0 = data["booms"][0]
    b0.update(tip_v_initial_fraction=0.0, tip_w_initial_fraction=0.0)
    _with_properties(data, b0, TAPER, "taper")
    data["initial"].update(roll_deg=20.0, yaw_deg=30.0, pitch_deg=40.0)
    data.setdefault("exudyn", {})["elements_per_boom"] = 8
    sc = Scenario.from_dict(data)
    b = sc.booms[0]
    state, system = held_hub_system(sc)
    mbs = system.mbs
    flex = quad(lambda x: (L10 - x) ** 2 / float(b.property_at(L10 - x, "bending_stiffness_v_Nm2")), 0.0, L10,
                epsabs=0.0, epsrel=1e-13)[0]  # fmt: skip
    delta = 1e-3 * L10
    F = delta / flex
    axes_N = state.hub.C_NB @ b.axes_B.T
    tip = system.boom_nodes[0][-1]
    mT = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=tip))
    mbs.AddLoad(ii.LoadForceVector(markerNumber=mT, loadVector=list(F * axes_N[:, 1])))
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.staticSolver.newton.relativeTolerance = 1e-10
    s.staticSolver.newton.absoluteTolerance = 1e-9
    s.linearSolver.solverType = exu.LinearSolverType.EXUdense
    mbs.SolveStatic(s)
    r_tip = np.array(mbs.GetNodeOutput(tip, exu.OutputVariableType.Position))
    rel = axes_N.T @ (r_tip - (state.hub.r_BN_N + state.hub.C_NB @ np.array(b.attach_m)))
    assert rel[1] == pytest.approx(delta, rel=2e-5)
    assert abs(rel[2]) < 1e-9 * L10


# ---------------------------------------------------------------------------------------------------------- mass
def _scaled(table: dict, kind: str, length_m: float) -> dict:
    """The test tables on a boom of another length (stations scaled)."""
    if kind == "taper":
        return dict(table)
    out = dict(table)
    out["material_coordinate_m"] = [x * length_m / L10 for x in table["material_coordinate_m"]]
    return out


def deploying_one_boom(table: dict | None, kind: str, elements: int = 8) -> Scenario:
    """A 100 kg hub (inertia 18 kg m^2) with one boom attached off the CM at (0.3, 0.2, 0) m along x, deploying
    3 -> 20 m at 0.1 m/s, gravity off; its properties ``table`` scaled to 20 m."""
    data = _raw("analytic_cantilever_modes")
    data["hub"] = {"mass_kg": 100.0, "inertia_kgm2": [18.0, 18.0, 18.0]}
    b = data["booms"][0]
    b.update(attach_m=[0.3, 0.2, 0.0], length_start_m=3.0, length_final_m=20.0, deploy_rate_mps=0.1,
             tip_v_initial_fraction=0.0, tip_w_initial_fraction=0.0)  # fmt: skip
    _with_properties(data, b, None if table is None else _scaled(table, kind, 20.0), kind)
    data.setdefault("exudyn", {})["elements_per_boom"] = elements
    return Scenario.from_dict(data)


def _closed_form_mass_inertia(sc: Scenario, L: float) -> tuple[float, np.ndarray]:
    """Total mass and inertia about the hub CM O_0 (hub axes) of the hub, the stowed material at O_i (a point
    mass) and the straight deployed material p(sigma) = a + (L - sigma) e, 0 <= sigma <= L, from the exact moments
    M_k = int_0^L rho sigma^k d sigma (``BoomSpec.material_moment_kgm``)."""
    b = sc.booms[0]
    a, e = np.array(b.attach_m), np.array(b.direction)
    M0, M1, M2 = (b.material_moment_kgm(0.0, L, k) for k in range(3))
    ms = b.material_mass_kg(L, b.length_final_m)
    c = a + L * e  # p = c - sigma e
    eye = np.eye(3)
    J = sc.hub.inertia + ms * ((a @ a) * eye - np.outer(a, a))
    J = J + (M0 * (c @ c) - 2.0 * M1 * (c @ e) + M2) * eye
    J = J - (M0 * np.outer(c, c) - M1 * (np.outer(c, e) + np.outer(e, c)) + M2 * np.outer(e, e))
    return sc.hub.mass_kg + b.material_mass_kg(0.0, b.length_final_m), J


def _model_mass_inertia(sc: Scenario, lengths_m: list[float]):
    """The model's mass and inertia about O_0 at each deployed length: the mesh grown and split as in a run
    (``mesh.needs_split``, ``BoomMesh.split_root``), laid straight along the boom axis, the hub at the origin
    with A = I; the inertia's columns are the angular momenta (``momentum.momentum``, the model's own sum over the
    material's density at every element's quadrature points) of unit rigid rotations about O_0. Also the Exudyn
    system's mass: hub body + sum of its cables' massPerLength x length."""
    from exudyn_model.mesh import arc_positions, needs_split
    from exudyn_model.system import HubState, ModelState

    mesh = exudyn_initial_state(sc, options_of(sc).elements_per_boom).meshes[0]
    b = sc.booms[0]
    a, e = np.array(b.attach_m), np.array(b.direction)
    out = []
    for L in lengths_m:
        t = (L - b.length_start_m) / 0.1
        while needs_split(mesh, t):
            mesh.split_root(0.0)
        mesh.lengths[0] = L - mesh.material_length
        s = arc_positions(mesh.lengths)
        mesh.q = np.hstack((a + np.outer(s, e), np.tile(e, (len(s), 1))))
        mesh.qd = np.zeros_like(mesh.q)
        dep = Deployment((L,), (0.0,))
        mp = hub_mass_properties(sc, dep)
        J = np.zeros((3, 3))
        for k in range(3):
            mesh.qd = np.zeros_like(mesh.q)
            state = ModelState(t, HubState(np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3)), [mesh])
            add_rigid_velocity(state, np.zeros(3), np.eye(3)[k])
            M, _, _, H = momentum(sc, state, mp, dep)
            J[:, k] = H
        at_rest = ModelState(t, HubState(np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3)), [mesh])
        plan = ExudynPlan.of(sc, options_of(sc))
        system = ExudynSystem(sc, at_rest, plan.EA, plan.EI, plan.options.lobatto_axial_integration)
        get = system.mbs.GetObjectParameter
        m_exu = get(system.oH, "mass") + sum(
            get(o, "massPerLength") * get(o, "length") for o in system.boom_elements[0]
        )
        # Exudyn's own mass matrix (cables + the material objects) on the boom's coordinates: the angular momentum
        # of a unit rigid rotation of all vector coordinates (positions and slopes), sum_a q_a x (M v)_a
        import exudyn as exu

        settings = exu.SimulationSettings()
        settings.linearSolver.solverType = exu.LinearSolverType.EXUdense
        solver = exu.MainSolverImplicitSecondOrder()
        solver.InitializeSolver(system.mbs, settings)
        solver.ComputeMassMatrix(system.mbs)
        idx = system.boom_idx[0].reshape(-1)
        M_boom = np.asarray(solver.GetSystemMassMatrix())[np.ix_(idx, idx)]
        vec = mesh.q.reshape(-1, 3)  # r0, r0', r1, r1', ... as 3-vectors
        J_exu = mp.inertia_ref_B.copy()
        for k in range(3):
            p_gen = (M_boom @ np.cross(np.eye(3)[k], vec).reshape(-1)).reshape(-1, 3)
            J_exu[:, k] += np.cross(vec, p_gen).sum(axis=0)
        out.append((M, J, m_exu, J_exu))
    return out


@pytest.mark.parametrize(("table", "kind"), [(STEPPED, "distribution"), (TAPER, "taper")], ids=["stepped", "tapered"])
def test_mass_and_inertia_at_several_deployed_lengths(table, kind):
    """The model's total mass and its inertia tensor about the hub CM at deployed lengths 3, 6.2, 8.3 (the
    stepped boom's step, 0.4 x 20 m, at the exit), 11.9, 15.35 and 20 m of a boom deploying 3 -> 20 m off the hub
    CM, after the splits a run makes, against the closed forms of the material's exact moments. The model's density
    is the material's at every element's quadrature points (5-point Gauss, exact for its piecewise-linear density
    on material elements, which never hold a step; the root element's composite rule is split at a step inside it),
    so both agree to round-off: 1e-12 relative (measured <= 6e-16). Likewise the Exudyn system's own: its mass
    (hub body with the stowed material + the cables' massPerLength x length) and the inertia of its assembled mass
    matrix (cables with the materials' means + the ObjectGenericODE2 corrections, measured <= 1e-15; without the
    corrections the cables alone are off by O(rho' l^3) per element)."""
    sc = deploying_one_boom(table, kind)
    lengths = [3.0, 6.2, 8.3, 11.9, 15.35, 20.0]
    worst = 0.0
    for L, (M, J, m_exu, J_exu) in zip(lengths, _model_mass_inertia(sc, lengths), strict=True):
        M_ref, J_ref = _closed_form_mass_inertia(sc, L)
        scale = np.abs(J_ref).max()
        worst = max(worst, abs(M / M_ref - 1), abs(m_exu / M_ref - 1), np.abs(J - J_ref).max() / scale)
        worst = max(worst, np.abs(J_exu - J_ref).max() / scale)
    assert worst < 1e-12, worst


# ---------------------------------------------------------------------------------------------------------- momentum
STEP_AT_9 = {
    "material_coordinate_m": [0.0, 9.0, 9.0, 15.0],
    "density_kgpm": [0.04, 0.04, 0.02, 0.02],
    "bending_stiffness_Nm2": [4.0, 4.0, 12.0, 12.0],
}


def spinning_two_booms(
    tables: list[tuple[dict | None, str]], projection: bool, duration_s: float = 120.0, exudyn: dict | None = None
) -> Scenario:
    """spin_deploy_flexible (0.1 rad/s) with two opposite booms deploying 5 -> 15 m at 0.1 m/s (stopping at 100 s),
    gravity off, 8 elements; boom properties from ``tables``; ``exudyn.momentum_projection`` as given, and the
    further ``[exudyn]`` options ``exudyn``."""
    data = _raw("spin_deploy_flexible")
    data["booms"] = [data["booms"][0], data["booms"][2]]
    for b, (table, kind) in zip(data["booms"], tables, strict=True):
        b.update(length_start_m=5.0, length_final_m=15.0)
        _with_properties(data, b, table, kind)
    data["orbit"]["gravity"] = False
    data["output"] = {"duration_s": duration_s, "step_s": 2.0}
    data["exudyn"] = {"elements_per_boom": 8, "momentum_projection": projection, **(exudyn or {})}
    return Scenario.from_dict(data)


def _conservation(df) -> tuple[float, float, float, list[float]]:
    """H drift (max |H - H0| / |H0|), the system CM's largest distance from the origin (it starts there at rest:
    the linear momentum's integral), the largest |dH| / |H| of a split event and the |dH| / |H| of the rate-jump
    events (each recorded before any projection)."""
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    events = df.attrs["model_settings"]["momentum_events"]
    assert sum(e["splits"] for e in events) >= 10
    split = [e["dH_rel"] for e in events if not e["rate_jump"]]
    jumps = [e["dH_rel"] for e in events if e["rate_jump"]]
    return (float(np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])),
            float(df["exu_cm_offset_m"].max()), max(split), jumps)  # fmt: skip


@pytest.mark.parametrize("projection", [False, True], ids=["projection_off", "projection_on"])
def test_angular_momentum_of_a_deploying_tapered_and_stepped_pair(projection):
    """Gravity off, a spinning hub with a tapered boom and an opposite stepped boom (step at sigma = 9 m, which
    passes the exit at 40 s and becomes a node at the split after it) deploying 5 -> 15 m and stopping at 100 s:
    12 splits and one rate jump in 120 s. The model's density field is the material's, so a split re-partitions it
    exactly: each split's |dH| / |H| is round-off (asserted < 1e-12; measured 0 with the projection off, 2e-16 on;
    with the elements' mean densities alone, two tapered booms: 1.5e-3 per split, H drift 4.6e-3). Without the
    projection H drifts by less than 5e-5 of |H| (measured 3.9e-6, off and on alike; a uniform pair of densities
    0.04 / 0.02 kg/m: 5.8e-6). The pair is unsymmetric, so the system CM would move if P were not kept: it stays
    within 5e-5 m of the origin (measured 8.9e-6 m; the uniform 0.04 / 0.02 pair: 2.8e-6 m). The rate jump at
    100 s (the hub's reaction, momentum.hub_takes_momentum, either way) changed H by 8.0e-6 before the hub took it
    (the uniform pair: 1.5e-5)."""
    from exudyn_model import simulate

    df = simulate(spinning_two_booms([(TAPER, "taper"), (STEP_AT_9, "distribution")], projection))
    drift, cm, split, jumps = _conservation(df)
    assert df.attrs["model_settings"]["momentum_projection"] is projection
    assert split < 1e-12, split
    assert drift < 5e-5, drift
    assert cm < 5e-5, cm
    assert len(jumps) == 1


def test_uniform_boom_given_as_a_distribution_reproduces_the_uniform_model():
    """The spinning pair (60 s, 6 splits per boom) with uniform booms, and with the same booms given as
    distributions of equal values at stations 0, 6, 15 m (a kink station, no step: the same mesh): the trajectories
    agree to round-off. The distribution path is the other code (per-element masses and EI from exact integrals,
    the ObjectGenericODE2 corrections of size ~1e-17, quadrature-point densities, the root's composite rule), so this
    checks it reduces to the uniform model: every channel within 1e-9 of its range (measured 2e-11, the boom-2
    node-1 y; the tip deflections 1.8e-11), the CM offset (round-off, ~1e-16 m) within 1e-12 m."""
    from exudyn_model import simulate

    rho, EI = 0.023024, 7.85
    table = {"material_coordinate_m": [0.0, 6.0, 15.0], "density_kgpm": [rho] * 3, "bending_stiffness_Nm2": [EI] * 3}
    runs = []
    for tables in ([(None, ""), (None, "")], [(table, "distribution"), (table, "distribution")]):
        sc = spinning_two_booms(tables, True, duration_s=60.0, exudyn={"modified_newton": False})
        # full Newton: it converges far past its tolerance, so two equal systems agree to round-off; the modified
        # Newton's stopping point inside the tolerance moves with round-off in the Jacobian (3e-8 of a channel's range)
        runs.append(simulate(sc))
    uniform, dist = runs
    cm = float(np.abs(uniform.exu_cm_offset_m - dist.exu_cm_offset_m).max())
    assert cm < 1e-12, cm  # the symmetric pair's CM stays at the origin to round-off (~1e-16 m; measured 1e-14)
    diffs = {}
    for c in uniform.columns:
        x, y = uniform[c].to_numpy(dtype=float), dist[c].to_numpy(dtype=float)
        if c in ("t_s", "exu_cm_offset_m") or not np.isfinite(x).any():
            continue
        # each channel against its range, at least its largest value, at least 1e-6 (in its SI unit: a channel that
        # stays near round-off, such as the root nodes' coordinates near the CM, ~1e-8 m)
        scale = max(float(np.ptp(x)), float(np.abs(x).max()), 1e-6)
        diffs[c] = float(np.nanmax(np.abs(y - x))) / scale
    worst = max(diffs, key=diffs.get)
    assert diffs[worst] < 1e-9, (worst, diffs[worst])


# ---------------------------------------------------------------------------------------------------------- loads
def test_compiled_loads_equal_the_scalar_formulas_with_distributions():
    """The per-step kernel (exudyn_model/kernel.py) on booms with properties along the material, against the scalar
    definitions: tidal element loads sum_g m_g S_g^T a(r_g) with the material's masses at each element's quadrature
    points (the root's composite rule, here with the step inside it), the sliding root material's inertia
    (``mesh.root_inertia_force`` with that quadrature) and the mechanism's thrust -rho(L) U^2 e with the density at
    the exit; and the segment table's hub mass properties and stowed masses against ``hub.hub_mass_properties`` for a
    tapered rigid boom too. A perturbed state with the orbit at 6 000 km; round-off: 1e-9 relative for the tidal
    field (a difference of terms 1e5 times larger, as tests/exudyn/test_exudyn_loads.py), 1e-12 for the rest."""
    from oracles.exudyn_loads import root_inertia_force

    from exudyn_model.gravity import rigid_line_loads, tidal_acceleration
    from exudyn_model.hermite import hermite
    from exudyn_model.kinematics import matrix_to_ep
    from exudyn_model.loads import BoomConstants, SegmentSchedule, StateLoads
    from exudyn_model.material import element_quadrature, node_sigma
    from exudyn_model.mesh import BoomMesh

    data = _raw("spin_deploy_flexible")
    data["booms"] = [data["booms"][0], data["booms"][2], data["booms"][1]]
    for b, (table, kind) in zip(data["booms"], [(TAPER, "taper"), (STEP_AT_9, "distribution"), (TAPER, "taper")]):
        b.update(length_start_m=5.0, length_final_m=15.0)
        _with_properties(data, b, table, kind)
    data["booms"][2]["rigid"] = True
    sc = Scenario.from_dict(data)
    rng = np.random.default_rng(13)
    t = 42.0  # L = 9.2 m: the stepped boom's step (sigma = 9) is 0.2 m inside its root element
    dep = deployment_at(sc, t)
    meshes = []
    for i, b in enumerate(sc.booms[:2]):
        lengths = [dep.lengths_m[i] - 3 * 2.0] + [2.0] * 3
        s = np.concatenate(([0.0], np.cumsum(lengths)))
        q = np.hstack((np.outer(s, b.direction), np.tile(b.direction, (5, 1)))) + 1e-3 * rng.normal(size=(5, 6))
        meshes.append(BoomMesh(i, b, 2.0, q, 1e-2 * rng.normal(size=(5, 6)), lengths))
    ang = 0.3
    A = np.array([[np.cos(ang), -np.sin(ang), 0.0], [np.sin(ang), np.cos(ang), 0.0], [0.0, 0.0, 1.0]])
    r_h = np.array([0.2, -0.1, 0.05])
    hub_ref = np.concatenate((r_h, matrix_to_ep(A)))
    hub_idx = np.arange(7)
    idx = [7 + np.arange(30).reshape(5, 6), 37 + np.arange(30).reshape(5, 6)]
    u = np.zeros(67)
    ud = np.zeros(67)
    for m, ix in zip(meshes, idx, strict=True):
        ud[ix] = m.qd
    consts = BoomConstants.of(sc)
    loads = StateLoads(sc, consts, meshes, hub_ref, hub_idx, idx, [m.q.copy() for m in meshes])
    tab = SegmentSchedule(sc, consts, t, 0.5, 2)
    R = tab.R[0]
    mu = sc.orbit.mu_m3ps2
    rates = np.array(dep.rates_mps)
    F, T, nf, _, _ = loads.compute(u, ud, R, tab.lengths[0], tab.stowed[0], rates, exit_rho=tab.exit_rho[0],
                                   mechanism=True, root_inertia=True, gravity=True)  # fmt: skip
    # scalar: tidal element loads and root inertia per mesh
    nf0 = []
    for m in meshes:
        sg = node_sigma(m.lengths)
        ec = m.element_coords()
        f = np.zeros((5, 6))
        for k, lk in enumerate(m.lengths):
            xi, _, mg = element_quadrature(m.spec, float(sg[k + 1]), lk, composite=k == 0)
            S = hermite(xi, lk)
            fe = np.einsum("g,gk,gc->kc", mg, S, tidal_acceleration(S @ ec[k], R, mu))
            f[k, :3] += fe[0]
            f[k, 3:] += fe[1]
            f[k + 1, :3] += fe[2]
            f[k + 1, 3:] += fe[3]
        xi, _, mg = element_quadrature(m.spec, m.material_length, m.lengths[0], composite=True)
        f[:2] += root_inertia_force(m.q[:2], m.qd[:2], m.lengths[0], 0.0, rates[m.index], quadrature=(xi, mg))
        nf0.append(f)
    nf0 = np.concatenate(nf0)
    assert np.abs(nf - nf0).max() <= 1e-9 * np.abs(nf0).max()
    # the stepped boom's root element holds the step: its composite rule is split there
    m1 = meshes[1]
    xi, w, _ = element_quadrature(sc.booms[1], m1.material_length, m1.lengths[0], composite=True)
    cut = 1.0 - (9.0 - m1.material_length) / m1.lengths[0]
    assert xi[:5].max() < cut < xi[5:].min() and w[:5].sum() == pytest.approx(cut, rel=1e-14)
    # the hub: its mass properties, the stowed masses and the exit densities
    mp = hub_mass_properties(sc, deployment_at(sc, t))
    assert abs(tab.mass[0] / mp.mass - 1.0) < 1e-13
    np.testing.assert_allclose(tab.com[0], mp.com_B, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(tab.inertia6[0], mp.exudyn_inertia(), rtol=1e-12)
    for i, b in enumerate(sc.booms):
        L = dep.lengths_m[i]
        assert tab.stowed[0, i] == pytest.approx(b.material_mass_kg(L, 15.0), rel=1e-13)
        assert tab.exit_rho[0, i] == pytest.approx(float(b.property_at(L, "density_kgpm")), rel=1e-14)
    # the rigid tapered boom's tidal loads: piecewise Gauss against a 4000-point midpoint sum of rho(sigma) a(r)
    b = sc.booms[2]
    L = dep.lengths_m[2]
    start, e = r_h + A @ np.array(b.attach_m), A @ np.array(b.direction)
    dF, dT = rigid_line_loads(start, e, L, b.density_kgpm, r_h, R, mu, spec=b)
    s = (np.arange(4000) + 0.5) * L / 4000
    r = start + np.outer(s, e)
    dm = b.property_at(L - s, "density_kgpm") * L / 4000
    fm = dm[:, None] * tidal_acceleration(r, R, mu)
    Fm, Tm = fm.sum(axis=0), np.cross(r - r_h, fm).sum(axis=0)
    assert np.abs(dF - Fm).max() < 1e-6 * np.abs(Fm).max()
    assert np.abs(dT - Tm).max() < 1e-6 * np.abs(Tm).max()


def test_steps_become_material_nodes_through_deployment():
    """The mesh of a stepped boom deploying 3 -> 20 m (step at sigma = 8 m, l_e = 2.5 m), grown and split as a run
    does: its material nodes are the multiples of l_e with the one within 0.3 l_e of the step (7.5 m) replaced by
    the step, once the root has given them off; no material element holds the step; material elements are 0.3 l_e
    to 1.3 l_e long, the root element l_e to 2.3 l_e; the step is a node from the split after it passes the exit
    (L >= 8 + l_e) on. Exact bookkeeping: to 1e-9 m."""
    from exudyn_model.material import node_sigma
    from exudyn_model.mesh import needs_split

    sc = deploying_one_boom(STEPPED, "distribution")
    b = sc.booms[0]
    le = 2.5
    grid = np.array([0.0, 2.5, 5.0, 8.0, 10.0, 12.5, 15.0, 17.5, 20.0])
    mesh = exudyn_initial_state(sc, options_of(sc).elements_per_boom).meshes[0]
    for L in np.arange(3.0, 20.0 + 1e-9, 0.05):
        t = (L - b.length_start_m) / 0.1
        while needs_split(mesh, t):
            mesh.split_root(0.0)
        mesh.lengths[0] = L - mesh.material_length
        sg = node_sigma(mesh.lengths)[1:]  # the material nodes, root side first
        assert np.abs(sg[:, None] - grid[None, :]).min(axis=1).max() < 1e-9, (L, sg)
        assert not np.any((sg[1:] < 8.0 - 1e-9) & (sg[:-1] > 8.0 + 1e-9)), (L, sg)  # no material element spans it
        mat = np.asarray(mesh.lengths[1:])
        assert mat.size == 0 or (mat.min() > 0.3 * le - 1e-9 and mat.max() < 1.3 * le + 1e-9), (L, mat)
        assert (mesh.n_elements == 1 and L < 2 * le) or le - 1e-9 < mesh.lengths[0] < 2.3 * le + 1e-9, (L, mesh.lengths)
        assert (np.abs(sg - 8.0).min() < 1e-9) == (L >= 8.0 + le - 1e-9), (L, sg)
