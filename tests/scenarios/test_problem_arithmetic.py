"""The problem-statement arithmetic every model starts from, done once in ``scenarios/``: the initial attitude and
body rates (``InitialSpec.C_BO`` / ``C_BN`` / ``omega_BN_B``, ``Scenario.initial_C_BN`` / ``initial_omega_BN_B``), the
order of a trajectory row (``scenarios.trajectory.row_columns``) and the suite's version (``package_version``).

Two kinds of test. Hand-composed cases check the functions against the frame rotations written out by hand
(docs/conventions.md). The models' own computations of the same facts (each model still has its copy until it
adopts these functions) must give the same numbers bit for bit, so that adopting them changes no trajectory; those
tests name the model function they hold equal and go when the model calls the shared one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import scenarios
from scenarios.frames import CONVENTIONS
from scenarios.model_interface import package_version
from scenarios.trajectory import BASE_COLUMNS, boom_columns, metadata, required_columns, row_columns

#: a library case whose hub is free, and attitudes and rates away from every singularity (the middle angle of each
#: convention stays within +-89.9 deg), in each convention
BASE = "gg_roll_impulse_fixed_rigid"
ATTITUDES = (
    [],
    ["initial.roll_deg=17.0", "initial.yaw_deg=-23.0", "initial.pitch_deg=41.0"],
    ["initial.roll_deg=-75.0", "initial.yaw_deg=60.0", "initial.pitch_deg=300.0", "initial.roll_rate_radps=0.01",
     "initial.yaw_rate_radps=-0.02", "initial.pitch_rate_radps=0.005"],
    ["initial.roll_deg=5.0", "initial.roll_rate_thetadot=1.5", "initial.yaw_rate_thetadot=-0.25",
     "initial.pitch_rate_thetadot=2.0"],
)  # fmt: skip


def _cases() -> list[scenarios.Scenario]:
    """Every library scenario, and the attitudes above in each convention."""
    out = list(scenarios.list_library())
    for convention in CONVENTIONS:
        for attitude in ATTITUDES:
            out.append(scenarios.load(BASE, [f"attitude.convention='{convention}'", *attitude]))
    return out


CASES = _cases()


def _thetadot0(sc: scenarios.Scenario) -> float:
    return float(sc.orbit.kepler.true_anomaly_rate_radps(0.0))


def _r1(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def _r2(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


# --------------------------------------------------------------------------- hand-composed cases
@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_zero_attitude_turns_with_the_orbital_frame(convention):
    """At zero angles and zero angle rates, in every convention, the hub is aligned with the orbital frame and turns
    with it: C_BO(0) = I, C_BN(0) = C_ON(0) and omega_BN_B(0) = theta'(0) z, exactly (each entry is one product
    with 1 or 0, so the comparison is bit for bit)."""
    sc = scenarios.load(BASE, [f"attitude.convention='{convention}'", "initial.roll_rate_thetadot=0.0"])
    assert (sc.initial.roll_rad, sc.initial.yaw_rad, sc.initial.pitch_rad) == (0.0, 0.0, 0.0)
    assert sc.initial.roll_rate_radps == sc.initial.yaw_rate_radps == sc.initial.pitch_rate_radps == 0.0
    np.testing.assert_array_equal(sc.initial.C_BO(sc.attitude), np.eye(3))
    np.testing.assert_array_equal(sc.initial_C_BN(), sc.orbit.kepler.dcm_orbital_from_inertial(0.0))
    np.testing.assert_array_equal(sc.initial_omega_BN_B(), [0.0, 0.0, _thetadot0(sc)])


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
@pytest.mark.parametrize("pitch_deg", [0.0, 37.0, -200.0])
def test_a_pure_pitch_rate_adds_to_the_orbital_rate(convention, pitch_deg):
    """Roll = yaw = 0, any pitch phi and a pitch rate phi': a motion in the orbit plane, the same in every
    convention. C_BO(0) = R3(phi) and omega_BN_B(0) = (theta'(0) + phi') z: the orbit normal is the body z axis,
    so the two rates add. Exact (every other term is a product with an exact 0 or 1)."""
    rate = 3.0e-3
    sc = scenarios.load(
        BASE,
        [f"attitude.convention='{convention}'", f"initial.pitch_deg={pitch_deg}", "initial.roll_rate_thetadot=0.0",
         f"initial.pitch_rate_radps={rate}"],
    )  # fmt: skip
    phi = sc.initial.pitch_rad
    c, s = math.cos(phi), math.sin(phi)
    np.testing.assert_array_equal(sc.initial.C_BO(sc.attitude), [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(sc.initial_omega_BN_B(), [0.0, 0.0, rate + _thetadot0(sc)])


def _by_hand(convention: str, first: float, middle: float, rates: dict[str, float], thetadot: float):
    """C_BO and omega_BN_B at pitch = 0, written out from docs/conventions.md: the first rotation ``first`` about
    x0 (R1) or y0 (R2), the second ``middle`` about the displaced y (R2) or x (R1); omega_BO_B = R_b e_a a' + e_b b' +
    e_z pitch', plus C_BO e_z theta'(0)."""
    ca, sa, cb, sb = math.cos(first), math.sin(first), math.cos(middle), math.sin(middle)
    (a_name, _), (b_name, _), _ = CONVENTIONS[convention]
    da, db, dp = rates[a_name], rates[b_name], rates["pitch"]
    if convention == "roll_y0_yaw_x_pitch_z":  # R1(middle) R2(first)
        C = np.array([[ca, 0.0, -sa], [sb * sa, cb, sb * ca], [cb * sa, -sb, cb * ca]])
        omega_BO = np.array([db, cb * da, -sb * da + dp])
    else:  # R2(middle) R1(first): roll_x0_yaw_y_pitch_z (roll, yaw) and yaw_x0_roll_y_pitch_z (yaw, roll)
        C = np.array([[cb, sb * sa, -sb * ca], [0.0, ca, sa], [sb, -cb * sa, cb * ca]])
        omega_BO = np.array([cb * da, db, sb * da + dp])
    return C, omega_BO + thetadot * C[:, 2]


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_roll_and_yaw_in_each_convention_by_hand(convention):
    """A roll and a yaw (pitch 0, 90 deg from every singularity: the middle angle 35 deg) with rates of all three
    angles, in each convention, against the rotations written out by hand (``_by_hand``). C_BO(0): exact (each entry
    of R_b R_a is one product of a cosine and a sine, the other terms exact zeros); omega_BN_B(0): to 4 ulp of its
    largest term, because the hand formula adds the same products in another order (and a fused multiply-add may
    skip one rounding). At zero attitude a roll rate turns the hub about x0 in the default and about y0 in the other
    two (docs/conventions.md)."""
    first, middle = CONVENTIONS[convention][0][0], CONVENTIONS[convention][1][0]
    angles = {first: -28.0, middle: 35.0}
    rates = {"roll": 4.0e-3, "yaw": -1.5e-3, "pitch": 2.5e-3}
    sc = scenarios.load(
        BASE,
        [f"attitude.convention='{convention}'", *(f"initial.{k}_deg={v}" for k, v in angles.items()),
         "initial.roll_rate_thetadot=0.0", *(f"initial.{k}_rate_radps={v}" for k, v in rates.items())],
    )  # fmt: skip
    ini = sc.initial
    C, omega = _by_hand(convention, getattr(ini, f"{first}_rad"), getattr(ini, f"{middle}_rad"), rates, _thetadot0(sc))
    np.testing.assert_array_equal(ini.C_BO(sc.attitude), C)
    np.testing.assert_array_equal(sc.initial_C_BN(), C @ sc.orbit.kepler.dcm_orbital_from_inertial(0.0))
    scale = max(abs(x) for x in [*rates.values(), _thetadot0(sc)])
    np.testing.assert_allclose(sc.initial_omega_BN_B(), omega, rtol=0.0, atol=4 * np.finfo(float).eps * scale)
    at_rest = scenarios.load(
        BASE, [f"attitude.convention='{convention}'", "initial.roll_rate_thetadot=0.0", "initial.roll_rate_radps=1e-3"]
    )
    axis = 0 if convention == "roll_x0_yaw_y_pitch_z" else 1
    expected = np.array([0.0, 0.0, _thetadot0(at_rest)])
    expected[axis] = 1e-3
    np.testing.assert_array_equal(at_rest.initial_omega_BN_B(), expected)


def test_a_driven_hub_starts_at_its_drive_rate():
    """A driven hub takes no [initial] rates; its inertial rate at t = 0 is its drive's, theta'(0) a, in hub axes
    (docs/conventions.md, "A driven hub"): zero for the smooth spin-up of Kane et al. (theta'(0) = 0), theta'(0) a for
    a rate table starting at 0.2 rad/s about a skew axis. Its attitude is the [initial] one. Exact (one product per
    component)."""
    kane = scenarios.load("literature_kane_spinup")
    assert kane.hub_drive is not None and kane.hub_drive.angle_rate_accel(0.0)[1] == 0.0
    np.testing.assert_array_equal(kane.initial_omega_BN_B(), [0.0, 0.0, 0.0])
    data = scenarios.read_toml(scenarios.library_paths()["literature_kane_spinup"])
    data["hub_drive"] = {"axis": [0.0, 0.6, 0.8], "t_s": [0.0, 10.0], "rate_radps": [0.2, 0.4]}
    table = scenarios.Scenario.from_dict(data)
    np.testing.assert_array_equal(table.initial_omega_BN_B(), 0.2 * np.array([0.0, 0.6, 0.8]))
    np.testing.assert_array_equal(table.initial_C_BN(), table.initial.C_BN(table.orbit, table.attitude))


# --------------------------------------------------------------------------- the models start from it
#: (scenario, overrides) cases with attitudes and rates in each convention, short enough to run every model on
START_CASES = [
    ("gg_roll_impulse_fixed_flexible", ["initial.pitch_deg=12.0", "initial.yaw_rate_thetadot=0.3"]),
    ("gg_pitch_impulse_fixed_rigid", ["attitude.convention='yaw_x0_roll_y_pitch_z'", "initial.roll_deg=5.0"]),
    ("spin_deploy_flexible", ["initial.roll_deg=3.0", "initial.roll_rate_thetadot=2.0"]),
]


@pytest.mark.parametrize("model", ["reference", "exudyn", "basilisk"])
@pytest.mark.parametrize("case", START_CASES, ids=lambda c: c[0])
def test_every_model_starts_from_the_problem_statements_initial_state(model, case):
    """Every model's trajectory starts from the state the problem statement composes (``Scenario.initial_C_BN`` and
    ``initial_omega_BN_B``, which the models call): its first row's body rates are ``initial_omega_BN_B`` to 1e-15
    rad/s (Exudyn carries omega in inertial axes and back: one rotation's round-off) and its angles the scenario's
    initial angles to 1e-12 rad (extracted again from C_BN); the schema columns come in ``row_columns`` order
    (reference, basilisk) or ``required_columns`` order (Exudyn's row dict)."""
    from comparisons.core import registry

    name, overrides = case
    spec = registry.get(model)
    sc = scenarios.load(name, [*overrides, f"output.duration_s={2 * scenarios.load(name).output.step_s}"])
    if spec.missing(sc):
        pytest.skip(f"{model} does not represent {name}")
    if model == "basilisk":
        pytest.importorskip("Basilisk")
    df = spec.simulate(sc, spec.options(sc))
    first = df.iloc[0]
    np.testing.assert_allclose(first[["omega_x_radps", "omega_y_radps", "omega_z_radps"]].to_numpy(dtype=float),
                               sc.initial_omega_BN_B(), rtol=0, atol=1e-15)  # fmt: skip
    ini = sc.initial
    np.testing.assert_allclose(first[["roll_rad", "yaw_rad", "pitch_rad"]].to_numpy(dtype=float),
                               [ini.roll_rad, ini.yaw_rad, ini.pitch_rad], rtol=0, atol=1e-12)  # fmt: skip
    schema_cols = [c for c in df.columns if c in set(required_columns(len(sc.booms)))]
    expected = required_columns(len(sc.booms)) if model == "exudyn" else row_columns(len(sc.booms))
    assert schema_cols == expected


# --------------------------------------------------------------------------- row columns
@pytest.mark.parametrize("n_booms", [1, 2, 4, 6, 16])
def test_row_columns_are_the_schema_columns_in_row_order(n_booms):
    """``row_columns`` holds the schema's columns (the same set as ``required_columns``, each once) in the order of a
    model's output row: time, angles, body rates, each boom's (length, tip v, tip w), H last; the order in which the
    comparisons measure channels (``compared_channels``, after the two time columns). ``required_columns`` keeps
    BASE_COLUMNS' order, H before the booms: the example adapter's frame and an external file read through a column
    map are built in that order, so changing it would change those frames' column order and their digests."""
    from comparisons.core.align import compared_channels

    rows, required = row_columns(n_booms), required_columns(n_booms)
    assert sorted(rows) == sorted(required) and len(set(rows)) == len(rows) == len(BASE_COLUMNS) + 3 * n_booms
    H = ["H_x_Nms", "H_y_Nms", "H_z_Nms"]
    booms = [c for i in range(1, n_booms + 1) for c in boom_columns(i)]
    assert rows == [c for c in BASE_COLUMNS if c not in H] + booms + H
    assert required == list(BASE_COLUMNS) + booms
    assert rows[2:] == compared_channels(n_booms)


# --------------------------------------------------------------------------- version
def test_one_package_version():
    """The suite's version has one source: ``package_version()`` is the installed distribution's version, or
    ``0+unknown`` from a source tree that is not installed, and every trajectory's metadata records that value."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        expected = version("deploying-boom-xval")
    except PackageNotFoundError:
        expected = "0+unknown"
    assert package_version() == expected
    sc = scenarios.load(BASE)
    assert metadata(sc, "m", {}, 0.0)["package_version"] == expected
