"""Two real outside tools' exports of the rigid fixed-boom gravity-gradient cases, end to end
(``docs/external/outside-tools.md``, issue 23).

``examples/outside_tools/basilisk_gravity_gradient.py`` (Basilisk's stock spacecraft, point-mass gravity and
GravityGradientEffector, RK4 at 1 s, MRPs) and ``examples/outside_tools/rigid_body_scipy.py`` (an in-house rigid-body
code: solve_ivp at its own variable steps, scalar-last quaternions, deg/s) are run as their users run them, on the
paper's rigid cases cut to 0.3 orbit, and their files are read through their column maps (``basilisk_map.toml``,
``scipy_map.toml``, the draft format of issue 23) by this test's own small reader of that draft (:func:`read_export`:
the suite's reader does not know the draft's keys yet). What is checked against what:

* the planar pitch libration against its exact closed form (a pendulum in 2 x pitch, Jacobi elliptic functions),
* the Jacobi integral of a rigid body in a circular orbit (a conserved quantity neither tool computes),
* H_N against C_NB I omega, the first row against the scenario's initial state,
* the two tools against each other (independent implementations agreeing), also on an eccentric orbit with skew
  booms and asymmetric tip bodies (every capability the maps declare),
* the files' time steps: Basilisk's own fixed step, not the scenario's grid; solve_ivp's variable steps.
"""

from __future__ import annotations

import ast
import importlib.util
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.interpolate import CubicSpline
from scipy.special import ellipj

import scenarios
from scenarios.model_interface import CAPABILITIES, required_capabilities

ROOT = Path(__file__).resolve().parents[3]
TOOLS = ROOT / "examples" / "outside_tools"
BASILISK_SCRIPT = TOOLS / "basilisk_gravity_gradient.py"
SCIPY_SCRIPT = TOOLS / "rigid_body_scipy.py"
MAPS = {"basilisk": TOOLS / "basilisk_map.toml", "scipy": TOOLS / "scipy_map.toml"}
PITCH, ROLL = "gg_pitch_impulse_fixed_rigid", "gg_roll_impulse_fixed_rigid"
FRACTION = 0.3  # of an orbit: past the pitch libration's first extreme, ~4000 Basilisk steps (< 1 s)
BASILISK_STEP_S = 1.0
#: an eccentric orbit, a non-zero initial true anomaly (C_BN(0) != identity), skew booms, asymmetric tip bodies
OTHER_CAPABILITIES = (
    "orbit.eccentricity=0.1",
    "orbit.true_anomaly0_deg=30.0",
    "booms.1.direction=[1.0, 1.0, 0.0]",
    "booms.2.direction=[-1.0, -1.0, 0.0]",
    "booms.*.tip_mass_kg=5.0",
    "booms.*.tip_inertia_kgm2=[0.8, 1.0, 1.5]",
)


def _module(path: Path):
    """The script as a module (registered under its file name: its dataclasses need it in ``sys.modules``)."""
    if path.stem in sys.modules:
        return sys.modules[path.stem]
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    return module


def _run_script(script: Path, scenario: str, out: Path, *args: str) -> subprocess.CompletedProcess:
    """The script as its user runs it (its own process; this worktree's ``scenarios`` first on the path)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run(
        [sys.executable, str(script), scenario, str(out), *args], cwd=ROOT, env=env, capture_output=True, text=True
    )


def _duration_s(name: str) -> float:
    return FRACTION * scenarios.load(name).orbit.kepler.period_s


# ---------------------------------------------------------------- the test's own reader of the draft map
def skew(v: np.ndarray) -> np.ndarray:
    """[v x] for each row of v, shape (n, 3, 3)."""
    z = np.zeros(len(v))
    return np.stack(
        [np.stack([z, -v[:, 2], v[:, 1]], -1), np.stack([v[:, 2], z, -v[:, 0]], -1),
         np.stack([-v[:, 1], v[:, 0], z], -1)], axis=1,
    )  # fmt: skip


def quaternion_matrix(q_last: np.ndarray) -> np.ndarray:
    """The matrix of scalar-last unit quaternions by the draft's formula (scipy's ``Rotation.from_quat(q).as_matrix()``,
    active): ``(w^2 - v.v) E + 2 v v^T + 2 w [v x]``."""
    q = q_last / np.linalg.norm(q_last, axis=1, keepdims=True)
    v, w = q[:, :3], q[:, 3]
    return ((w * w - np.einsum("ni,ni->n", v, v))[:, None, None] * np.eye(3) + 2.0 * np.einsum("ni,nj->nij", v, v)
            + 2.0 * w[:, None, None] * skew(v))  # fmt: skip


def mrp_matrix(p: np.ndarray) -> np.ndarray:
    """The matrix of MRPs by the draft's formula (scipy's ``Rotation.from_mrp(p).as_matrix()``): through the
    quaternion ``(2 p, 1 - p.p) / (1 + p.p)``, any set (a shadow set too)."""
    pp = np.einsum("ni,ni->n", p, p)[:, None]
    return quaternion_matrix(np.hstack((2.0 * p, 1.0 - pp)) / (1.0 + pp))


RATE_UNITS = {"rad/s": 1.0, "deg/s": np.pi / 180.0}


def read_export(csv_path: Path, map_path: Path, scenario) -> dict[str, np.ndarray]:
    """Time, C_BN, omega_BN_B (rad/s) and H_N of an export, as its draft map says: the attitude's representation,
    scalar order, which matrix (C_BR or C_RB) and frame (inertial; orbital through the scenario's C_ON), the rates'
    unit, axes and reference, the [columns] table (only the parts of the draft these maps use)."""
    m = tomllib.loads(map_path.read_text())
    # round_trip: pandas' default CSV float parser drops digits (0.000916887297030063 -> 0.00091688729703, 7e-14)
    df = pd.read_csv(csv_path, float_precision="round_trip")
    t = df[m["time"]["column"]].to_numpy(float) * {"s": 1.0, "min": 60.0}[m["time"]["unit"]] + m["time"]["offset_s"]
    att = m["attitude"]
    params = df[att["columns"]].to_numpy(float)
    if att["representation"] == "mrp":
        C = mrp_matrix(params)
    else:
        assert att["representation"] == "quaternion"
        C = quaternion_matrix(params if att["scalar"] == "last" else np.roll(params, -1, axis=1))
    # scipy's (active) formula gives the transpose of the suite's (docs/external/attitude.md: Shuster's, passive)
    C_BR = C.transpose(0, 2, 1) if att["matrix"] == "C_BR" else C
    if att["frame"] == "inertial":
        C_BN = C_BR
    else:
        C_BN = np.array([c @ scenario.orbit.kepler.dcm_orbital_from_inertial(ti) for c, ti in zip(C_BR, t)])
    rates = m["rates"]
    assert rates["axes"] == "body" and rates["relative_to"] == "inertial"
    omega = df[rates["columns"]].to_numpy(float) * RATE_UNITS[rates["unit"]]
    H = df[[m["columns"][f"H_{k}_Nms"] for k in "xyz"]].to_numpy(float)
    return {"t": t, "C_BN": C_BN, "omega": omega, "H_N": H}


def test_reader_formulas_are_scipys():
    """This test's own reader builds the matrix by scipy's formula and transposes it for ``matrix = "C_BR"`` (the
    suite's formula, docs/external/attitude.md, is Shuster's, scipy's transpose): its hand formulas equal
    ``Rotation.from_quat`` / ``from_mrp`` ``.as_matrix()`` to round-off (1e-14), a shadow
    MRP set (|p| > 1) included."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(3)
    q = rng.normal(size=(20, 4))
    assert np.abs(quaternion_matrix(q) - Rotation.from_quat(q).as_matrix()).max() < 1e-14
    p = rng.normal(size=(20, 3))  # many with |p| > 1
    assert np.abs(mrp_matrix(p) - Rotation.from_mrp(p).as_matrix()).max() < 1e-14


def test_basilisk_sigma_BN_is_the_mrp_of_C_NB_in_scipys_formula():
    """Why the Basilisk map says ``matrix = "C_BR"``: Basilisk's own ``MRP2C(sigma_BN)`` is [BN] = C_BN (Schaub's
    passive formula, the suite's), and scipy's formula gives its transpose from the same numbers (round-off,
    1e-15)."""
    pytest.importorskip("Basilisk")
    from Basilisk.utilities import RigidBodyKinematics

    p = np.array([[0.1, -0.2, 0.3], [0.9, 0.4, -0.7]])
    for row, C in zip(p, mrp_matrix(p)):
        assert np.abs(np.array(RigidBodyKinematics.MRP2C(row)) - C.T).max() < 1e-15


# ---------------------------------------------------------------- the scripts' independence and mass properties
@pytest.mark.parametrize("script", [BASILISK_SCRIPT, SCIPY_SCRIPT], ids=["basilisk", "scipy"])
def test_scripts_import_no_model_and_no_comparisons(script):
    """Outside tools: each script imports only the standard library, numpy, scipy, Basilisk and the problem statement
    ``scenarios`` (the user's harness), never a model package of the suite nor ``comparisons`` (read from the
    source: every import statement, also those inside functions)."""
    allowed = {"Basilisk", "numpy", "scipy", "scenarios", *sys.stdlib_module_names}
    tops = set()
    for node in ast.walk(ast.parse(script.read_text())):
        if isinstance(node, ast.Import):
            tops |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            tops.add((node.module or "").split(".")[0])
    assert tops <= allowed, tops - allowed
    assert "scenarios" in tops


def _point_mass_truth(sc, n: int = 4000) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CM and inertia about the CM of the rigid system as a cloud of point masses: each deployed rod cut into n
    pieces (midpoint rule), the stowed material and the tip masses as points, the tip bodies' own moments added
    along their boom axes built here from ``direction`` and ``normal``."""
    masses, points, own = [sc.hub.mass_kg], [np.zeros(3)], sc.hub.inertia.copy()
    for b in sc.booms:
        a, L = np.array(b.attach_m), float(b.length_m_at(0.0))
        ex = np.array(b.direction) / np.linalg.norm(b.direction)
        ez = np.array(b.normal) - np.dot(b.normal, ex) * ex
        ez /= np.linalg.norm(ez)
        ey = np.cross(ez, ex)
        s = (np.arange(n) + 0.5) * L / n
        masses += [b.density_kgpm * L / n] * n + [b.density_kgpm * (b.length_final_m - L), b.tip_mass_kg]
        points += list(a + s[:, None] * ex) + [a, a + L * ex]
        own = own + sum(J * np.outer(e, e) for J, e in zip(b.tip_inertia_kgm2, (ex, ey, ez)))
    m, r = np.array(masses), np.array(points)
    c = (m[:, None] * r).sum(0) / m.sum()
    d = r - c
    inertia = own + np.einsum("n,nij->ij", m, np.einsum("ni,ni->n", d, d)[:, None, None] * np.eye(3)
                              - np.einsum("ni,nj->nij", d, d))  # fmt: skip
    return float(m.sum()), c, inertia


def test_paper_case_inertia_by_hand():
    """The paper's rigid case by hand: booms along hub x, I_xx = 18, I_yy = I_zz = 1535 + 2 rho L^3 / 3
    (= 16884.33 kg m^2), CM at the hub CM, mass 100 + 2 rho L; both scripts' formulas to round-off (1e-12)."""
    sc = scenarios.load(PITCH)
    rho, L = 0.023024, 100.0
    want = np.diag([18.0, 1535.0 + 2.0 * rho * L**3 / 3.0, 1535.0 + 2.0 * rho * L**3 / 3.0])
    mass, c, I_bsk = _module(BASILISK_SCRIPT).rigid_mass_properties(sc)
    I_scipy = _module(SCIPY_SCRIPT).rigid_inertia(sc)
    assert mass == pytest.approx(100.0 + 2.0 * rho * L, rel=1e-14) and np.abs(c).max() < 1e-12
    assert np.abs(I_bsk - want).max() < 1e-12 * want.max() and np.abs(I_scipy - want).max() < 1e-12 * want.max()


def test_inertia_against_a_point_mass_cloud():
    """A hand-composed asymmetric case (boom1 skew and offset, boom2 shorter, tip bodies with
    J_y != J_z): both scripts' closed forms against the point-mass cloud of :func:`_point_mass_truth`, whose
    midpoint rule errs by ~1/(4 n^2) relative (1.6e-8 at n = 4000): tolerance 1e-7 of the largest moment."""
    sc = scenarios.load(PITCH, [
        "booms.1.direction=[1.0, 0.5, -0.3]", "booms.1.normal=[0.0, 0.0, 1.0]", "booms.1.attach_m=[0.4, 0.2, -0.1]",
        "booms.2.length_start_m=60.0", "booms.2.length_final_m=60.0",
        "booms.*.tip_mass_kg=3.0", "booms.*.tip_inertia_kgm2=[3.0, 1.5, 2.0]",
    ])  # fmt: skip
    mass, c, I_want = _point_mass_truth(sc)
    m_bsk, c_bsk, I_bsk = _module(BASILISK_SCRIPT).rigid_mass_properties(sc)
    I_scipy = _module(SCIPY_SCRIPT).rigid_inertia(sc)
    assert m_bsk == pytest.approx(mass, rel=1e-12)
    assert np.abs(c_bsk - c).max() < 1e-9 * np.abs(c).max()
    for I in (I_bsk, I_scipy):
        assert np.abs(I - I_want).max() < 1e-7 * np.abs(I_want).max()


def test_the_certify_suite_is_what_both_tools_represent():
    """``examples/outside_tools/suite.toml`` (the suite the exports certify against) starts with the two rigid
    fixed-boom paper cases; each scenario needs only capabilities both scripts (and so both maps) declare, and
    together they need every one of them (so a certificate can say CONFORMS, not "on what was tested")."""
    from scenarios.suites import suite_from_path

    entries = suite_from_path(TOOLS / "suite.toml")
    assert [e.name for e in entries][:2] == [PITCH, ROLL]
    needed: set[str] = set()
    for e in entries:
        need = required_capabilities(scenarios.load(e.name, e.overrides))
        assert need <= _module(BASILISK_SCRIPT).CAPABILITIES and need <= _module(SCIPY_SCRIPT).CAPABILITIES
        needed |= need
    assert needed == _module(BASILISK_SCRIPT).CAPABILITIES == _module(SCIPY_SCRIPT).CAPABILITIES


@pytest.mark.parametrize("script", [BASILISK_SCRIPT, SCIPY_SCRIPT], ids=["basilisk", "scipy"])
def test_a_scenario_it_cannot_represent_is_refused(script, tmp_path):
    """Bending booms are beyond a rigid-body tool: the script exits 2 naming the capability (no traceback, no
    file), before it imports Basilisk or integrates anything."""
    res = _run_script(script, PITCH, tmp_path, "--set", "booms.*.rigid=false")
    assert res.returncode == 2, res.stderr
    assert "flexible_booms" in res.stderr and "Traceback" not in res.stderr
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------- the exports
@pytest.fixture(scope="module")
def scipy_exports(tmp_path_factory):
    out = tmp_path_factory.mktemp("scipy")
    for name in (PITCH, ROLL):
        res = _run_script(SCIPY_SCRIPT, name, out, "--duration-s", repr(_duration_s(name)))
        assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(scope="module")
def basilisk_exports(tmp_path_factory):
    pytest.importorskip("Basilisk")
    out = tmp_path_factory.mktemp("basilisk")
    for name in (PITCH, ROLL):
        res = _run_script(BASILISK_SCRIPT, name, out, "--duration-s", repr(_duration_s(name)),
                          "--step-s", repr(BASILISK_STEP_S))  # fmt: skip
        assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(params=["basilisk", "scipy"])
def export(request):
    """(tool, folder) for each tool; the Basilisk one skips when Basilisk is not importable."""
    return request.param, request.getfixturevalue(f"{request.param}_exports")


def _read(tool: str, folder: Path, name: str, overrides=()) -> tuple[object, dict[str, np.ndarray]]:
    sc = scenarios.load(name, overrides)
    return sc, read_export(folder / f"{name}.csv", MAPS[tool], sc)


def test_maps_name_the_exports_columns(export):
    """Each map, read by the suite's reader and resolved for the scenario, maps every schema column (the reader
    refuses a map that leaves one out), refers only to columns its file has, and declares exactly the capabilities
    its script accepts."""
    from comparisons.external import load_column_map

    tool, folder = export
    cmap = load_column_map(MAPS[tool])
    smap = cmap.for_scenario(scenarios.load(PITCH))
    header = set(pd.read_csv(folder / f"{PITCH}.csv", nrows=0).columns)
    assert set(smap.their_columns()) <= header, set(smap.their_columns()) - header
    m = tomllib.loads(MAPS[tool].read_text())
    script = _module(BASILISK_SCRIPT if tool == "basilisk" else SCIPY_SCRIPT)
    assert set(m["capabilities"]) == script.CAPABILITIES <= set(CAPABILITIES)


def test_time_steps_are_the_tools_own(export):
    """The rows are the tool's own steps, not the scenario's output grid: Basilisk every 1 s (its RK4 step; the
    scenario asks for 20 s / 10 s) up to the first step at or past the requested duration, solve_ivp at steps
    varying by more than 10x, off the grid but at t = 0, ending at the requested duration (1e-9 s)."""
    tool, folder = export
    column = tomllib.loads(MAPS[tool].read_text())["time"]["column"]
    for name in (PITCH, ROLL):
        sc = scenarios.load(name)
        t = pd.read_csv(folder / f"{name}.csv", float_precision="round_trip")[column].to_numpy(float)
        dt = np.diff(t)
        assert t[0] == 0.0 and np.all(dt > 0.0)
        if tool == "basilisk":
            assert np.abs(dt - BASILISK_STEP_S).max() < 1e-9 and BASILISK_STEP_S != sc.output.step_s
            assert 0.0 <= t[-1] - _duration_s(name) < BASILISK_STEP_S
        else:
            assert dt.max() > 10.0 * dt.min()
            on_grid = np.abs(t / sc.output.step_s - np.round(t / sc.output.step_s)) < 1e-9
            assert on_grid.sum() == 1  # t = 0 only
            assert abs(t[-1] - _duration_s(name)) < 1e-9


@pytest.mark.parametrize("name", [PITCH, ROLL])
def test_first_row_is_the_scenario_initial_state(export, name):
    """Row 0, read through the map, is ``Scenario.initial_C_BN()`` and ``initial_omega_BN_B()``: the scripts write
    ``repr`` floats and the reader parses them exactly, so only the MRP/quaternion round trip remains (1e-15; measured
    <= 3e-16)."""
    tool, folder = export
    sc, d = _read(tool, folder, name)
    assert np.abs(d["C_BN"][0] - sc.initial_C_BN()).max() < 1e-15
    assert np.abs(d["omega"][0] - sc.initial_omega_BN_B()).max() < 1e-15 * np.abs(d["omega"][0]).max()


@pytest.mark.parametrize("name", [PITCH, ROLL])
def test_H_is_I_omega_in_inertial_axes(export, name):
    """The H columns are the angular momentum about the CM in inertial axes: C_NB I_C omega_BN_B at every row, with
    I_C the paper case's hand inertia (diag(18, I_t, I_t)); Basilisk's totRotAngMomPntC_N and the scipy tool's own
    product agree with it to round-off in the products (measured <= 1e-15 relative; tolerance 1e-13)."""
    tool, folder = export
    sc, d = _read(tool, folder, name)
    I_t = 1535.0 + 2.0 * 0.023024 * 100.0**3 / 3.0
    I_C = np.diag([18.0, I_t, I_t])
    want = np.einsum("nji,jk,nk->ni", d["C_BN"], I_C, d["omega"])
    assert np.abs(d["H_N"] - want).max() < 1e-13 * np.abs(want).max()


def _pitch_closed_form(sc, t: np.ndarray) -> np.ndarray:
    """Planar pitch phi(t) of a rigid body in a circular orbit started at phi = 0 with phi'(0) = n: with hub x
    radial, z the orbit normal, Euler about z gives I_z phi'' = -(3/2) n^2 (I_y - I_x) sin 2 phi, a pendulum in
    psi = 2 phi with omega_0^2 = 3 n^2 (I_y - I_x) / I_z; from psi = 0, psi' = 2 n:
    sin(psi / 2) = kappa sn(omega_0 t | kappa^2), kappa = psi'(0) / (2 omega_0) (here 0.578, amplitude 35 deg)."""
    I_t = 1535.0 + 2.0 * 0.023024 * 100.0**3 / 3.0  # I_y = I_z about the CM; I_x = 18 (hand inertia)
    n = sc.orbit.kepler.mean_motion_radps
    w0 = n * np.sqrt(3.0 * (I_t - 18.0) / I_t)
    kappa = n / w0
    sn, _, _, _ = ellipj(w0 * t, kappa**2)
    return np.arcsin(kappa * sn)


def _C_BO(sc, t: np.ndarray, C_BN: np.ndarray) -> np.ndarray:
    return np.array([c @ sc.orbit.kepler.dcm_orbital_from_inertial(ti).T for c, ti in zip(C_BN, t)])


def test_pitch_libration_matches_its_closed_form(export):
    """The pitch case is planar and exactly a pendulum (:func:`_pitch_closed_form`): both exports' pitch
    (C_BO = R3(phi), phi = atan2(C_BO[0,1], C_BO[0,0])) follow the elliptic-function solution over 0.3 orbit, past
    the first extreme, and stay in the plane (C_BO[2,2] = 1). Tolerances from the integrators: Basilisk's RK4 at
    1 s with omega h ~ 1e-3 errs at most ~(omega h)^4 ~ 1e-12 rad (measured 1.6e-14): 1e-12; solve_ivp at rtol 1e-10
    (measured 2.5e-10 rad): 3e-9. Against an amplitude of 0.62 rad, a sign or frame error is off by ~1."""
    tool, folder = export
    sc, d = _read(tool, folder, PITCH)
    C_BO = _C_BO(sc, d["t"], d["C_BN"])
    pitch = np.arctan2(C_BO[:, 0, 1], C_BO[:, 0, 0])
    want = _pitch_closed_form(sc, d["t"])
    assert np.abs(want).max() > 0.6
    assert np.abs(pitch - want).max() < (1e-12 if tool == "basilisk" else 3e-9)
    assert np.abs(C_BO[:, 2, 2] - 1.0).max() < 1e-12


@pytest.mark.parametrize(
    ("old", "new"),
    [('matrix = "C_BR"', 'matrix = "C_RB"'), ('scalar = "last"', 'scalar = "first"'),
     ('unit = "deg/s"', 'unit = "rad/s"')],
    ids=["transposed", "scalar-first", "rates-in-rad"],
)  # fmt: skip
def test_a_wrong_map_is_caught(scipy_exports, tmp_path, old, new):
    """The checks have power over the maps: the scipy export read through its map with one declaration wrong (the
    transposed matrix, the scalar at the wrong end, deg/s taken for rad/s) misses the pitch closed form by more than
    1 rad or the initial rates by more than their size (measured: 3.7 rad, 3.1 rad, 0.026 rad/s)."""
    wrong = tmp_path / "map.toml"
    wrong.write_text(MAPS["scipy"].read_text().replace(old, new))
    sc = scenarios.load(PITCH)
    d = read_export(scipy_exports / f"{PITCH}.csv", wrong, sc)
    C_BO = _C_BO(sc, d["t"], d["C_BN"])
    pitch_error = np.abs(np.arctan2(C_BO[:, 0, 1], C_BO[:, 0, 0]) - _pitch_closed_form(sc, d["t"])).max()
    rate_error = np.abs(d["omega"][0] - sc.initial_omega_BN_B()).max() / np.abs(sc.initial_omega_BN_B()).max()
    assert pitch_error > 1.0 or rate_error > 1.0


@pytest.mark.parametrize("name", [PITCH, ROLL])
def test_jacobi_integral_is_conserved(export, name):
    """A rigid body in a circular orbit under first-order gravity gradient conserves the Jacobi integral
    J = 1/2 w^T I w + n^2 / 2 (3 o1^T I o1 - o3^T I o3), w = omega_BO_B, o1 and o3 the radial and orbit-normal unit
    vectors in B (the orbital frame rotates uniformly at n). Its drift, over the scale n^2 I_t of its terms: Basilisk's
    RK4 at 1 s measured 1e-14 (tolerance 1e-12), solve_ivp at rtol 1e-10 measured 5e-10 (tolerance 5e-9)."""
    tool, folder = export
    sc, d = _read(tool, folder, name)
    I_t = 1535.0 + 2.0 * 0.023024 * 100.0**3 / 3.0
    I_C = np.diag([18.0, I_t, I_t])
    n = sc.orbit.kepler.mean_motion_radps
    C_BO = _C_BO(sc, d["t"], d["C_BN"])
    w = d["omega"] - n * C_BO[:, :, 2]
    o1, o3 = C_BO[:, :, 0], C_BO[:, :, 2]

    def quad(v: np.ndarray) -> np.ndarray:
        return np.einsum("ni,ij,nj->n", v, I_C, v)

    J = 0.5 * quad(w) + 0.5 * n**2 * (3.0 * quad(o1) - quad(o3))
    assert np.ptp(J) / (n**2 * I_t) < (1e-12 if tool == "basilisk" else 5e-9)


def _agreement(sc, bsk: dict, sp: dict) -> tuple[float, float, float]:
    """Largest differences of C_BN, omega (relative to its largest value) and H_N (relative), at the scipy tool's
    times, Basilisk's 1 s samples interpolated by a cubic spline (error ~ (omega h)^4 ~ 1e-12)."""
    at = sp["t"]
    C_b = CubicSpline(bsk["t"], bsk["C_BN"].reshape(-1, 9))(at).reshape(-1, 3, 3)
    w_b = CubicSpline(bsk["t"], bsk["omega"])(at)
    H_b = CubicSpline(bsk["t"], bsk["H_N"])(at)
    dC = np.abs(np.einsum("nki,nkj->nij", sp["C_BN"], C_b) - np.eye(3)).max()
    dw = np.abs(sp["omega"] - w_b).max() / np.abs(sp["omega"]).max()
    dH = np.abs(sp["H_N"] - H_b).max() / np.abs(sp["H_N"]).max()
    return float(dC), float(dw), float(dH)


@pytest.mark.parametrize("name", [PITCH, ROLL])
def test_the_two_tools_agree(basilisk_exports, scipy_exports, name):
    """Two independent implementations (Basilisk's spacecraft with MRPs and a numerically integrated orbit; an in-house
    quaternion code with its own Kepler solver), each read through its own map, give the same C_BN, omega_BN_B and
    H_N over 0.3 orbit: to 3e-9 (the scipy tool's own error, as against the pitch closed form; measured 2.5e-10)."""
    sc, bsk = _read("basilisk", basilisk_exports, name)
    _, sp = _read("scipy", scipy_exports, name)
    assert max(_agreement(sc, bsk, sp)) < 3e-9


def test_the_two_tools_agree_on_every_declared_capability(tmp_path):
    """The capabilities the maps declare beyond the paper's cases, in one run: an eccentric orbit (e = 0.1) from a
    true anomaly of 30 deg (so C_BN(0) is not the identity and the orbit elements and frames are exercised), skew
    booms and asymmetric tip bodies (products of inertia, a three-axis motion). Basilisk and the scipy tool agree
    through their maps over 0.2 orbit (measured 4e-11; tolerance as for the paper's cases, 3e-9), and both start at
    the scenario's initial state (round-off)."""
    pytest.importorskip("Basilisk")
    sc = scenarios.load(ROLL, OTHER_CAPABILITIES)
    assert required_capabilities(sc) == _module(SCIPY_SCRIPT).CAPABILITIES
    duration = 0.2 * sc.orbit.kepler.period_s
    _module(BASILISK_SCRIPT).run(ROLL, tmp_path / "b", duration_s=duration, overrides=OTHER_CAPABILITIES)
    _module(SCIPY_SCRIPT).run(ROLL, tmp_path / "s", duration_s=duration, overrides=OTHER_CAPABILITIES)
    _, bsk = _read("basilisk", tmp_path / "b", ROLL, OTHER_CAPABILITIES)
    _, sp = _read("scipy", tmp_path / "s", ROLL, OTHER_CAPABILITIES)
    for d in (bsk, sp):
        assert np.abs(d["C_BN"][0] - sc.initial_C_BN()).max() < 1e-15
    assert np.abs(sc.initial_C_BN() - np.eye(3)).max() > 0.1
    assert max(_agreement(sc, bsk, sp)) < 3e-9


@pytest.mark.parametrize("tool", ["basilisk", "scipy"])
def test_each_export_certifies_on_the_outside_tools_suite(tool, tmp_path):
    """End to end, as the doc shows: each tool run on every scenario of ``examples/outside_tools/suite.toml`` at the
    library durations (Basilisk at its own 1 s step, the scipy code at its own variable steps), its files certified
    with ``xval certify NAME --trajectories FOLDER --map MAP --suites SUITE``: CONFORMS (exit 0), every declared
    capability exercised, every scenario passing its own criteria; the scipy export resampled onto the grid (its
    rows are not the grid's) with the estimate in the evidence, Basilisk's taken at the grid times exactly (its
    1 s rows contain the grid). The same files with the matrix declared transposed: DOES NOT CONFORM, every
    scenario failing (the certification has power over the declaration)."""
    import json
    import tomllib

    from comparisons.cli import main

    if tool == "basilisk":
        pytest.importorskip("Basilisk")
    script = _module(BASILISK_SCRIPT if tool == "basilisk" else SCIPY_SCRIPT)
    suite = TOOLS / "suite.toml"
    entries = tomllib.loads(suite.read_text())["scenarios"]
    for entry in entries:
        name, sets = (entry, ()) if isinstance(entry, str) else (entry["name"], tuple(entry.get("set", ())))
        script.run(name, tmp_path / "exports", overrides=sets)
    model = tomllib.loads(MAPS[tool].read_text())["model"]
    out = tmp_path / "certify"
    rc = main(["certify", model, "--trajectories", str(tmp_path / "exports"), "--map", str(MAPS[tool]),
               "--suites", str(suite), "--out", str(out), "--quiet", "--no-plots"])  # fmt: skip
    doc = json.loads((out / "conformance.json").read_text())
    assert rc == 0 and doc["outcome"] == "CONFORMS", doc["outcome"]
    assert {r["name"]: r["verdict"] for r in doc["results"]} == dict.fromkeys(
        [e if isinstance(e, str) else e["name"] for e in entries], "pass"
    )
    report = (out / "suite" / "report.md").read_text()
    assert ("resampled onto the grid" in report) == (tool == "scipy")
    # the same files with the attitude's matrix declared the wrong way round: every scenario fails
    wrong = tmp_path / "wrong.toml"
    wrong.write_text(MAPS[tool].read_text().replace('matrix = "C_BR"', 'matrix = "C_RB"'))
    rc = main(["certify", model, "--trajectories", str(tmp_path / "exports"), "--map", str(wrong),
               "--suites", str(suite), "--out", str(tmp_path / "wrong"), "--quiet", "--no-plots"])  # fmt: skip
    doc = json.loads((tmp_path / "wrong" / "conformance.json").read_text())
    assert rc == 1 and doc["outcome"] == "DOES NOT CONFORM"
    assert {r["verdict"] for r in doc["results"]} == {"fail"}
