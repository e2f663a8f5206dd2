"""A commanded hub torque (``[hub_torque]``, ``scenarios/hub_torque.py``) in the schema and in both models.

The table's interpolation and its refusals (each naming the key, exit 2 from the CLI); the closed form of a rigid
spacecraft torqued about a principal axis; the inertial angular-momentum balance ``dH = int C_NB tau_B dt`` of a
flexible deploying spacecraft from each model's own attitude output; the two models against each other with and
without gravity through the comparison machinery (the library scenarios' own criteria).
"""

from __future__ import annotations

import copy
import importlib
import math

import numpy as np
import pytest

import reference_model
from scenarios.frames import dcm_body_from_orbital, rot3
from scenarios.hub_torque import HubTorqueSpec
from scenarios.library import library_paths, load, read_toml
from scenarios.model_interface import required_capabilities
from scenarios.schema import Scenario
from scenarios.tables import ScenarioError

#: a rigid spacecraft: hub plus one rigid 5 m boom along hub x (z stays a principal axis about the system CM)
HUB_J = (10.0, 20.0, 30.0)
BOOM_RHO, BOOM_L, HUB_M = 1.0, 5.0, 100.0


def _rigid(torque: dict, **top) -> dict:
    data = {
        "name": "torque_closed_form",
        "source": "tests/cross_model/test_hub_torque.py: a rigid body torqued about a principal axis",
        "orbit": {"gravity": False},
        "hub": {"mass_kg": HUB_M, "inertia_kgm2": [[HUB_J[0], 0, 0], [0, HUB_J[1], 0], [0, 0, HUB_J[2]]]},
        "booms": [
            {
                "name": "b1",
                "direction": [1.0, 0.0, 0.0],
                "normal": [0.0, 0.0, 1.0],
                "density_kgpm": BOOM_RHO,
                "bending_stiffness_Nm2": 1000.0,
                "rigid": True,
                "length_start_m": BOOM_L,
                "length_final_m": BOOM_L,
            }
        ],
        "output": {"duration_s": 12.0, "step_s": 0.5},
        "hub_torque": torque,
    }
    data.update(top)
    return data


LINEAR = {
    "t_s": [0.0, 2.0, 5.0, 7.0],
    "torque_x_Nm": [0.0, 0.0, 0.0, 0.0],
    "torque_y_Nm": [0.0, 0.0, 0.0, 0.0],
    "torque_z_Nm": [0.0, 3.0, 3.0, 1.0],
}
STEP = {
    "interpolation": "step",
    "t_s": [0.0, 2.0, 5.0, 7.0],
    "torque_x_Nm": [0.0, 0.0, 0.0, 0.0],
    "torque_y_Nm": [0.0, 0.0, 0.0, 0.0],
    "torque_z_Nm": [1.0, 3.0, -2.0, 0.0],
}


def _table_integral(spec: HubTorqueSpec, t: float) -> np.ndarray:
    """int_0^t tau dt of the table, exactly: trapezoids of the linear pieces, rectangles of the step ones."""
    out = np.zeros(3)
    ts = spec.t_s
    for k in range(len(ts) - 1):
        a, b = ts[k], min(ts[k + 1], t)
        if b <= a:
            break
        v0 = np.array(spec.torque_Nm[k])
        vb = spec.torque_B_at(b) if b < ts[k + 1] else np.array(spec.torque_Nm[k + 1])
        out += (b - a) * (v0 if spec.interpolation == "step" else 0.5 * (v0 + vb))
    return out


# --------------------------------------------------------------------------- the table
def test_interpolations_and_breakpoints():
    """Linear: piecewise linear between entries, zero after the last (a jump from 1 N m at 7 s); step: each value
    holds to the next entry (right-continuous), zero after the last. Exact values; the pieces reproduce the table on
    their closed intervals (an integrator's end-of-interval evaluation gets the left limit)."""
    lin = Scenario.from_dict(_rigid(LINEAR)).hub_torque
    step = Scenario.from_dict(_rigid(STEP)).hub_torque
    assert lin.interpolation == "linear" and step.interpolation == "step"
    assert lin.torque_B_at(1.0)[2] == pytest.approx(1.5)
    assert lin.torque_B_at(6.0)[2] == pytest.approx(2.0)
    assert lin.torque_B_at(7.0 - 1e-12)[2] == pytest.approx(1.0)
    assert np.all(lin.torque_B_at(7.0) == 0.0) and np.all(lin.torque_B_at(100.0) == 0.0)
    assert step.torque_B_at(1.999)[2] == 1.0 and step.torque_B_at(2.0)[2] == 3.0 and step.torque_B_at(6.9)[2] == -2.0
    assert np.all(step.torque_B_at(7.0) == 0.0)
    assert lin.breakpoints_s == step.breakpoints_s == (2.0, 5.0, 7.0)
    t_ref, tau, slope = lin.piece_at(6.0)  # the piece [5, 7], its end included
    assert (tau + slope * (7.0 - t_ref))[2] == pytest.approx(1.0)
    t_ref, tau, slope = step.piece_at(4.0)
    assert (tau + slope * (5.0 - t_ref))[2] == 3.0
    assert _table_integral(lin, 100.0)[2] == pytest.approx(3.0 + 9.0 + 4.0)
    assert _table_integral(step, 100.0)[2] == pytest.approx(2.0 + 9.0 - 4.0)


def _bad(**changes) -> dict:
    torque = copy.deepcopy(LINEAR)
    torque.update(changes)
    return torque


@pytest.mark.parametrize(
    ("torque", "top", "key"),
    [
        (_bad(torque_y_Nm=[0.0, 0.0, 0.0]), {}, "hub_torque.torque_y_Nm"),  # unequal lengths
        (_bad(t_s=[0.0, 2.0, 2.0, 7.0]), {}, "hub_torque.t_s"),  # not strictly increasing
        (_bad(t_s=[0.0, 5.0, 2.0, 7.0]), {}, "hub_torque.t_s"),  # decreasing
        (_bad(t_s=[1.0, 2.0, 5.0, 7.0]), {}, "hub_torque.t_s"),  # not from 0
        (_bad(t_s=[0.0, 1e-9, 5.0, 7.0]), {}, "hub_torque.t_s"),  # too close to cut at
        (_bad(torque_x_Nm=[0.0, math.nan, 0.0, 0.0]), {}, "hub_torque.torque_x_Nm"),  # NaN
        (_bad(torque_z_Nm=[0.0, 1e10, 0.0, 0.0]), {}, "hub_torque.torque_z_Nm"),  # out of range
        (_bad(torque_z_Nm=[0.0, True, 0.0, 0.0]), {}, "hub_torque.torque_z_Nm"),  # a bool is no number
        (_bad(t_s=[0.0]), {}, "hub_torque.t_s"),  # one entry
        (_bad(t_s="0, 1"), {}, "hub_torque.t_s"),  # no list
        (_bad(interpolation="cubic"), {}, "hub_torque.interpolation"),
        (_bad(interpolation="step"), {}, "hub_torque.torque_z_Nm"),  # a step table's last entry must be zero
        (_bad(torque_Nm=[1.0, 2.0]), {}, "hub_torque.torque_Nm"),  # unknown key
        (  # with a prescribed rotation
            LINEAR,
            {"hub_drive": {"axis": [0.0, 0.0, 1.0], "spinup_rate_radps": 0.1, "spinup_time_s": 10.0}},
            "hub_torque",
        ),
        (  # 1e6 N m for 7 s on a 10 kg m^2 hub: up to 7e5 rad/s, beyond the revolutions bound
            _bad(torque_z_Nm=[0.0, 1e6, 1e6, 0.0]),
            {},
            "hub_torque.t_s",
        ),
    ],
)
def test_hostile_tables_are_refused_naming_the_key(torque, top, key):
    """Unequal lengths, non-increasing or non-zero-start times, entries closer than an integrator can cut, NaN, out
    of the documented range, a bool, one entry, a string, an unknown interpolation, a step table not ending in zero,
    an unknown key, a [hub_drive] beside it and a command that implies too many revolutions: ScenarioError naming
    the key to change."""
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        Scenario.from_dict(_rigid(torque, **top))


def test_a_bad_torque_table_exits_2_from_the_cli(capsys, tmp_path):
    """`xval show` on a file whose [hub_torque] has unequal lengths exits 2 with one `error:` line naming the key,
    no traceback (the pattern of tests/comparisons/test_cli_inputs.py)."""
    from comparisons.cli import main

    text = library_paths()["torque_spinup_deploying_booms"].read_text()
    bad = tmp_path / "bad_torque.toml"
    bad.write_text(text.replace("torque_y_Nm = [0.0, 0.0, 0.0,  0.0,  0.0,  0.0,  0.0,  0.0]", "torque_y_Nm = [0.0]"))
    assert bad.read_text() != text
    rc = main(["show", str(bad)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.startswith("error: ") and "hub_torque.torque_y_Nm" in err and "Traceback" not in err
    rc = main(["show", str(library_paths()["torque_spinup_deploying_booms"])])
    assert rc == 0, capsys.readouterr().err


def test_commanded_hub_torque_capability():
    """A [hub_torque] requires `commanded_hub_torque`; all three built-in models declare it."""
    from basilisk_model.options import CAPABILITIES as BSK
    from exudyn_model import SPEC as EXU
    from reference_model import SPEC as REF

    sc = load("torque_spinup_deploying_booms")
    assert "commanded_hub_torque" in required_capabilities(sc)
    assert "commanded_hub_torque" not in required_capabilities(load("spin_deploy_flexible"))
    assert "commanded_hub_torque" in REF.default_capabilities() and "commanded_hub_torque" in EXU.default_capabilities()
    assert "commanded_hub_torque" in BSK


# --------------------------------------------------------------------------- closed form
def _jz_system() -> float:
    """The rigid spacecraft's moment about z through the system CM: hub + rod from the hub CM, parallel axes."""
    m_b = BOOM_RHO * BOOM_L
    c = m_b * BOOM_L / 2.0 / (HUB_M + m_b)
    return HUB_J[2] + m_b * BOOM_L**2 / 3.0 - (HUB_M + m_b) * c * c


def _simulators():
    sims = [("reference", reference_model.simulate, 1e-7)]
    if importlib.util.find_spec("exudyn") is not None:
        sims.append(("exudyn", importlib.import_module("exudyn_model").simulate, 2e-6))
    if importlib.util.find_spec("Basilisk") is not None:
        sims.append(("basilisk", importlib.import_module("basilisk_model").simulate, 1e-12))
    return sims


@pytest.mark.parametrize("table", [LINEAR, STEP], ids=["linear", "step"])
@pytest.mark.parametrize(("model", "simulate", "rel"), _simulators(), ids=[s[0] for s in _simulators()])
def test_rigid_principal_axis_closed_form(table, model, simulate, rel):
    """Rigid spacecraft, gravity off, torque about the principal axis z: omega_z(t) = omega_z(0) + (1/J_z) int tau_z
    (the exact trapezoids / rectangles of the table), no rate about x or y, H_z changes by the integral.

    Tolerances, relative to the command's peak rate change: reference 1e-7 (its rtol 1e-8 on a
    piecewise-polynomial rate cut at every entry: measured 1.4e-8 linear, 4e-15 step); Exudyn 2e-6 at 0.01 s steps
    (``[exudyn] step_s``): generalized-alpha's error is second order in h, mostly its start-up offset at each segment
    (restarted at every entry) against a torque that ramps: measured 2.7e-5, 9.7e-6, 3.1e-7 (linear) and 2.0e-5,
    5.1e-6, 1.6e-7 (step) at h = 0.083, 0.05, 0.0089 s. Basilisk 1e-12: it holds each step's exact mean of the table
    (basilisk_model.modules.step_mean_torque_B), and about a principal axis RK4 integrates a rate that is linear in
    that impulse exactly (measured 3e-15)."""
    sc = Scenario.from_dict(_rigid(table, exudyn={"step_s": 0.01}))
    df = simulate(sc)
    t = df.t_s.to_numpy()
    expect = np.array([_table_integral(sc.hub_torque, tk)[2] for tk in t])
    w = df.omega_z_radps.to_numpy()
    scale = np.abs(expect).max() / _jz_system()
    assert np.abs(w - w[0] - expect / _jz_system()).max() < rel * scale
    assert np.abs(df[["omega_x_radps", "omega_y_radps"]].to_numpy()).max() < 1e-12
    H = df.H_z_Nms.to_numpy()
    assert np.abs(H - H[0] - expect).max() < rel * np.abs(expect).max()


@pytest.mark.parametrize("table", [LINEAR, STEP], ids=["linear", "step"])
def test_rigid_closed_form_compiled_radau5(table):
    """The same closed form with the reference model's compiled Radau IIA (``reference.method = "radau5"``), which
    gets the torque's piece through the kernel arguments of each cut: to 1e-12 of the rate change (Radau IIA is
    exact for the quadratic rate of a linear piece; measured 4.9e-16 linear, 3.5e-16 step)."""
    sc = Scenario.from_dict(_rigid(table, reference={"method": "radau5"}))
    df = reference_model.simulate(sc)
    assert df.attrs["model_settings"]["method_used"] == "radau5"
    expect = np.array([_table_integral(sc.hub_torque, tk)[2] for tk in df.t_s]) / _jz_system()
    w = df.omega_z_radps.to_numpy()
    assert np.abs(w - w[0] - expect).max() < 1e-12 * np.abs(expect).max()


# --------------------------------------------------------------------------- flexible, deploying: the H balance
@pytest.fixture(scope="module")
def spinup_runs():
    sc = load("torque_spinup_deploying_booms")
    runs = {"reference": reference_model.simulate(sc)}
    if importlib.util.find_spec("exudyn") is not None:
        runs["exudyn"] = importlib.import_module("exudyn_model").simulate(sc)
    return sc, runs


def _inertial_torque(sc: Scenario, df) -> tuple[np.ndarray, np.ndarray]:
    """``C_NB tau_B`` on the output grid from the trajectory's own attitude (C_BN = C_BO(angles) C_ON(nu), C_ON =
    R3(nu): docs/conventions.md), and the hub rate there."""
    t = df.t_s.to_numpy()
    nu = sc.orbit.kepler.true_anomaly_rad(t)
    g = np.array(
        [
            (dcm_body_from_orbital(r, y, p, sc.attitude.convention) @ rot3(n)).T @ sc.hub_torque.torque_B_at(tk)
            for r, y, p, n, tk in zip(df.roll_rad, df.yaw_rad, df.pitch_rad, nu, t, strict=True)
        ]
    )
    return g, df[["omega_x_radps", "omega_y_radps", "omega_z_radps"]].to_numpy()


@pytest.mark.parametrize("model", ["reference", "exudyn"])
def test_angular_momentum_balance_flexible_deploying(spinup_runs, model):
    """Four flexible booms deploying 5-15 m while a torque table spins the hub up (8 N m s about z) and a roll pulse
    (0.2 N m s about hub x) tilts it, gravity off: the inertial H(t) - H(0) equals int_0^t C_NB tau_B dt, computed by
    trapezoids on the 1 s output grid from the model's own attitude output (every entry of the table is on the grid).

    Tolerance per axis: twice the trapezoid error estimate sum h^3 / 12 |d^2/dt^2 (C_NB tau_B)| with
    d^2/dt^2 = C_NB (w x (w x tau) + w' x tau + 2 w x tau'), w and w' from the output, bounding every component by
    the norm (4.3e-3 N m s here: a loose bound; measured 3.0e-4 / 4.7e-4 N m s about x / y in both models, about z,
    the spin axis, 2e-6 reference and 3.1e-4 Exudyn), plus the model's own
    angular-momentum keeping through the deployment: 1e-4 of the 8 N m s (Exudyn's element splits and momentum
    restoration; the reference keeps H to its rtol)."""
    sc, runs = spinup_runs
    if model not in runs:
        pytest.skip("exudyn not installed")
    df = runs[model]
    g, w = _inertial_torque(sc, df)
    t = df.t_s.to_numpy()
    h = np.diff(t)
    cum = np.concatenate((np.zeros((1, 3)), np.cumsum(0.5 * (g[1:] + g[:-1]) * h[:, None], axis=0)))
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    # the trapezoid error estimate, in body axes (its norm bounds every inertial component)
    tau = np.array([sc.hub_torque.torque_B_at(tk) for tk in t])
    tau_dot = np.array([sc.hub_torque.piece_at(tk)[2] for tk in t])
    w_dot = np.gradient(w, t, axis=0)
    curv = np.linalg.norm(np.cross(w, np.cross(w, tau)) + np.cross(w_dot, tau) + 2.0 * np.cross(w, tau_dot), axis=1)
    per_interval = h**3 / 12.0 * np.maximum(curv[1:], curv[:-1])
    quad_err = 2.0 * np.sum(per_interval)
    tol = quad_err + 1e-4 * 8.0
    err = np.abs(H - H[0] - cum).max(axis=0)
    assert np.all(err < tol), (err, tol)
    assert np.linalg.norm(cum[-1] - np.array([0.0, 0.0, 8.0])) < 0.25  # the command's 8 N m s, turned by the roll
    assert np.abs(H[-1] - H[0])[2] > 7.9  # the spin-up happened


@pytest.mark.exudyn
def test_models_agree_spinup_deploying(spinup_runs, tmp_path):
    """Gravity off: both models meet the scenario's own criteria (tip deflections within 5 % normalized, measured
    0.67 %; omega_z within 5e-4 rad/s, measured 5.3e-5; H_z within 0.01 N m s, measured 3.1e-4) through the
    comparison machinery (``comparisons.judge.compare_frames``, the code of `xval validate`)."""
    from comparisons.judge import compare_frames

    sc, runs = spinup_runs
    if "exudyn" not in runs:
        pytest.skip("exudyn not installed")
    result = compare_frames(sc, runs["reference"], runs["exudyn"], tmp_path, recording=False, plots=False)
    assert result.verdict == "pass", result.checks


@pytest.mark.exudyn
def test_models_agree_with_gravity_torque_slew(tmp_path):
    """With gravity: a 20 min pitch torque ramp (6 N m s) on the 100 m flexible gravity-gradient satellite in both
    models; they meet the scenario's own criteria (tips 2 % normalized, measured 0.20 %; pitch 1e-3 rad, measured
    8.8e-5; H_z 0.01 N m s, measured 6.1e-4), and each model's pitch rate after the pulse exceeds its start by
    roughly the impulse over the pitch inertia (the pulse did act: 6 / 1.69e4 = 3.5e-4 rad/s, the libration
    moves it by tens of percent)."""
    pytest.importorskip("exudyn")
    from comparisons.judge import compare_frames

    exu_sim = importlib.import_module("exudyn_model")
    sc = load("torque_slew_gravity_gradient")
    assert {"commanded_hub_torque", "gravity_gradient_on_booms"} <= required_capabilities(sc)
    ref, exu = reference_model.simulate(sc), exu_sim.simulate(sc)
    result = compare_frames(sc, ref, exu, tmp_path, recording=False, plots=False)
    assert result.verdict == "pass", result.checks
    for df in (ref, exu):
        assert 1e-4 < df.pitch_rad.abs().max() and df.omega_z_radps.abs().max() > 2e-4 + df.omega_z_radps.iloc[0]


def test_library_torque_tables_read_as_written():
    """The library scenarios' tables parse to what their files say (entries, interpolation), so the docstrings'
    impulses hold: 8 N m s about z and 0.2 about x in the spin-up, 6 N m s about z in the slew."""
    spin = load("torque_spinup_deploying_booms").hub_torque
    slew = load("torque_slew_gravity_gradient").hub_torque
    assert _table_integral(spin, 1e9) == pytest.approx([0.2, 0.0, 8.0])
    assert _table_integral(slew, 1e9) == pytest.approx([0.0, 0.0, 6.0])
    assert read_toml(library_paths()["torque_slew_gravity_gradient"])["hub_torque"]["interpolation"] == "linear"


def test_basilisk_step_mean_is_the_exact_table_integral():
    """``step_mean_torque_B`` times the step is the exact integral of the table over the step, also for steps that
    hold an entry, a jump or the table's end (against the trapezoids / rectangles of ``_table_integral``, exact for
    both interpolations: round-off, 1e-13 of the impulse)."""
    from basilisk_model.modules import step_mean_torque_B

    for table in (LINEAR, STEP):
        spec = Scenario.from_dict(_rigid(table)).hub_torque
        for t0, t1 in ((0.0, 0.3), (1.9, 2.2), (4.5, 7.5), (6.9, 9.0), (8.0, 9.0)):
            impulse = step_mean_torque_B(spec, t0, t1) * (t1 - t0)
            exact = _table_integral(spec, t1) - _table_integral(spec, t0)
            assert np.abs(impulse - exact).max() < 1e-13 * max(1.0, np.abs(exact).max())
