"""A driven hub ([hub_drive]): the prescribed profile, the Kane, Ryan & Banerjee (1987) spin-up in both models, the
centrifugal stiffening of a beam on a hub turning at a constant rate, and the extrusion from a rotating base.

Every run here is short (the spin-up's 30 s of model time, 3 s per model); the tolerances say where they come from.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import exudyn_model as exu_sim  # noqa: E402
import reference_model
from reference_model.failures import DEFLECTION_LIMIT_FRACTION
from scenarios.library import apply_overrides, library_paths, load, read_toml
from scenarios.model_interface import required_capabilities
from scenarios.schema import Scenario
from scenarios.tables import ScenarioError

#: Southwell coefficient of the first flapping mode of a uniform cantilever rotating about its root (hub radius 0)
SOUTHWELL_K1 = 1.193
#: first root of cos(b) cosh(b) = -1
BETA1 = 1.8751040687119611
#: first flapping frequency of a uniform cantilever rotating about its root (hub radius 0), omega / sqrt(EI / rho L^4),
#: at the non-dimensional rotation speeds Omega / sqrt(EI / rho L^4) = 0 .. 12: the exact (Frobenius series) values
#: of Wright, Smith, Thresher & Wang (1982), "Vibration modes of centrifugally stiffened beams", J. Appl. Mech.
#: 49(1), 197-202, Table 1, as reproduced by later work (e.g. Banerjee 2000, J. Sound Vib. 233(5), 857-875)
WRIGHT_1982_FLAP = (3.5160, 3.6816, 4.1373, 4.7973, 5.5850, 6.4495, 7.3604, 8.2996, 9.2568, 10.2257, 11.2023,
                    12.1843, 13.1702)  # fmt: skip


def _library(name: str, overrides: list[str] | None = None) -> Scenario:
    path = library_paths()[name]
    return Scenario.from_dict(apply_overrides(read_toml(path), overrides or [])) if overrides else load(path)


def _with_drive(drive: dict, **top) -> Scenario:
    data = read_toml(library_paths()["literature_kane_spinup"])
    data.pop("hub_drive")
    data["hub_drive"] = drive
    data.update(top)
    return Scenario.from_dict(data)


# --------------------------------------------------------------------------- the profile
def test_spinup_profile_matches_its_closed_form():
    """The spin-up of Kane et al. (1987): theta' is the published (Omega_s / T_s) [t - (T_s / 2 pi) sin(2 pi t/T_s)],
    theta its integral (adaptive quadrature of theta', to 1e-10 rad) and theta'' its derivative (central
    differences, truncation ~h^2 theta'''' ~ 1e-7), continuous at T_s where Omega_s is then held; theta(T_s) =
    Omega_s T_s / 2. Tolerances: quadrature and finite-difference error, not physics."""
    sc = _library("literature_kane_spinup")
    d = sc.hub_drive
    W, T = 6.0, 15.0
    for t in (0.0, 0.7, 3.0, 7.5, 11.2, 14.99, 15.0, 22.0):
        theta, rate, acc = d.angle_rate_accel(t)
        tt = min(t, T)
        assert rate == pytest.approx((W / T) * (tt - T / (2 * math.pi) * math.sin(2 * math.pi * tt / T)), abs=1e-12)
        integral, _ = quad(lambda s: d.angle_rate_accel(s)[1], 0.0, t, epsabs=1e-12, epsrel=1e-12, limit=200)
        assert theta == pytest.approx(integral, abs=1e-9)
        if t > 1e-3:
            h = 1e-4
            fd = (d.angle_rate_accel(t + h)[1] - d.angle_rate_accel(t - h)[1]) / (2 * h)
            assert acc == pytest.approx(fd, abs=1e-6)
    assert d.angle_rate_accel(T)[0] == pytest.approx(W * T / 2, rel=1e-14)
    assert d.angle_rate_accel(T - 1e-9)[2] == pytest.approx(0.0, abs=1e-8)  # smooth: no acceleration jump at T_s
    assert d.max_abs_accel_radps2() == pytest.approx(2 * W / T)


def test_time_tables_interpolate_as_stated():
    """The two table forms: ``rate_radps`` alone is piecewise linear in the rate, its angle the exact integral;
    with ``angle_rad`` the angle is the cubic Hermite through the angles and rates (it passes through both at the
    entries, and a cubic theta(t) = t^3 sampled with its rates is reproduced exactly). Tolerances: round-off."""
    lin = _with_drive({"axis": [0.0, 0.0, 2.0], "t_s": [0.0, 2.0, 5.0], "rate_radps": [0.0, 1.0, 1.0]}).hub_drive
    assert lin.axis == (0.0, 0.0, 1.0)
    assert lin.angle_rate_accel(1.0) == pytest.approx((0.25, 0.5, 0.5))
    assert lin.angle_rate_accel(6.0) == pytest.approx((1.0 + 3.0 + 1.0, 1.0, 0.0))
    ts = [0.0, 0.5, 1.2, 1.5]
    cubic = _with_drive(
        {"axis": [0.0, 0.0, 1.0], "t_s": ts, "angle_rad": [t**3 for t in ts], "rate_radps": [3 * t * t for t in ts]},
        output={"duration_s": 1.5, "step_s": 0.05},
    ).hub_drive
    for t in np.linspace(0.0, 1.499, 17):
        assert cubic.angle_rate_accel(t) == pytest.approx((t**3, 3 * t * t, 6 * t), abs=1e-12)


@pytest.mark.parametrize(
    ("drive", "extra", "key"),
    [
        ({"axis": [0.0, 0.0, 1.0]}, {}, "hub_drive.spinup_rate_radps"),
        ({"axis": [0.0, 0.0, 0.0], "spinup_rate_radps": 1.0, "spinup_time_s": 1.0}, {}, "hub_drive.axis"),
        ({"axis": [0.0, 0.0, 1.0], "spinup_rate_radps": 6.0, "spinup_time_s": 0.1}, {}, "hub_drive.spinup_time_s"),
        ({"axis": [0.0, 0.0, 1.0], "t_s": [0.0, 1.0], "angle_rad": [0.0, 1.0]}, {}, "hub_drive.rate_radps"),
        ({"axis": [0.0, 0.0, 1.0], "t_s": [1.0, 2.0], "rate_radps": [0.0, 1.0]}, {}, "hub_drive.t_s"),
        (
            {"axis": [0.0, 0.0, 1.0], "spinup_rate_radps": 1.0, "spinup_time_s": 1.0},
            {"initial": {"pitch_rate_radps": 0.1}},
            "initial.pitch_rate_radps",
        ),
    ],
)
def test_invalid_drives_are_refused_naming_the_key(drive, extra, key):
    """A drive without a profile, a zero axis, a too fast spin-up (120 rad/s^2 > 100), a table without rates, one not
    starting at 0 and an initial rate given with a drive are refused, each naming the key to change."""
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        _with_drive(drive, **extra)


def test_driven_hub_capability():
    """A [hub_drive] requires `driven_hub`; the built-in models declare it, the Basilisk and example models do not
    (they report such a scenario as not applicable)."""
    from basilisk_model.options import CAPABILITIES as BSK
    from exudyn_model import SPEC as EXU
    from reference_model import SPEC as REF

    sc = _library("literature_kane_spinup")
    assert "driven_hub" in required_capabilities(sc)
    assert "driven_hub" in REF.default_capabilities() and "driven_hub" in EXU.default_capabilities()
    assert "driven_hub" not in BSK


# --------------------------------------------------------------------------- Kane, Ryan & Banerjee (1987)
@pytest.fixture(scope="module")
def kane_runs():
    sc = _library("literature_kane_spinup")
    return sc, reference_model.simulate(sc), exu_sim.simulate(sc)


def test_kane_spinup_bounded_returns_and_models_agree(kane_runs):
    """The spin-up with the geometrically right theory: the in-plane tip deflection lags by a bounded peak (here
    0.575 m at t = 6.75 s in the reference model; the paper's figure is not checked, docs/literature.md) during the
    spin-up and returns toward zero once the rate is held (|v| < 1 % of the peak over the last 15 s: the residual free
    vibration). The two models agree to 2 % of the peak over the whole run (measured 0.7 %, 4 mm: 2 modes against
    8 elements) and the hub follows the prescribed angle (both models' hub rate is theta' to the Exudyn integrator's
    velocity error, 1e-4 relative). The drive torques agree to 5 % of their peak (measured 0.5 %; the joint
    reaction is the more discretisation-sensitive quantity)."""
    sc, ref, exu = kane_runs
    t = ref.t_s.to_numpy()
    v_ref, v_exu = ref.boom1_tip_v_m.to_numpy(), exu.boom1_tip_v_m.to_numpy()
    peak = np.abs(v_ref).max()
    assert 0.3 < peak < 1.0
    assert np.abs(v_ref[t > 15.0]).max() < 0.01 * peak
    assert np.abs(v_exu[t > 15.0]).max() < 0.02 * peak
    assert np.abs(v_ref - v_exu).max() < 0.02 * peak
    theta_dot = np.array([sc.hub_drive.angle_rate_accel(x)[1] for x in t])
    assert np.abs(ref.omega_z_radps.to_numpy() - theta_dot).max() < 1e-12
    assert np.abs(exu.omega_z_radps.to_numpy() - theta_dot).max() < 2e-3 * 6.0
    tq_ref, tq_exu = ref.ref_hub_torque_z_Nm.to_numpy(), exu.exu_hub_torque_z_Nm.to_numpy()
    assert np.abs(tq_ref - tq_exu).max() < 0.05 * np.abs(tq_ref).max()


def test_kane_spinup_without_foreshortening_diverges(kane_runs):
    """Without the foreshortening (geometric stiffening) terms the in-plane frequency falls as
    omega^2 = omega_0^2 - Omega^2, and the beam diverges once the rate passes the first cantilever frequency
    omega_0 = (beta_1 L / L)^2 sqrt(EI / rho A) = 3.7977 rad/s (beta_1 L = 1.8751), which the spin-up profile passes
    at t = 8.51 s: the classic failure of the linear theory that Kane et al. (1987) exposed. The reference model
    stops at the first output time after that at which a modal coordinate exceeds half the boom's length
    (|a_k| > 0.5 L = 5 m, reference_model.failures.DEFLECTION_LIMIT_FRACTION; with the modes of unit mean square a
    first-mode coordinate a is a tip deflection of 2 a), with the tip beyond 5 x the correct peak. The scenario's
    text states those numbers (it said 3.75 rad/s and about 9 s, and a deflection limit)."""
    _, ref, _ = kane_runs
    correct_peak = np.abs(ref.boom1_tip_v_m.to_numpy()).max()
    sc = _library("literature_kane_spinup_no_stiffening")
    b = sc.booms[0]
    omega0 = (BETA1 / b.length_start_m) ** 2 * math.sqrt(b.bending_stiffness_v_Nm2 / b.density_kgpm)
    assert omega0 == pytest.approx(3.7977, abs=5e-5)
    t_cross = brentq(lambda t: sc.hub_drive.angle_rate_accel(t)[1] - omega0, 0.0, sc.hub_drive.spinup_time_s)
    assert t_cross == pytest.approx(8.51, abs=5e-3)
    text = sc.raw["assumptions"]
    assert "3.7977 rad/s" in text and "8.51 s" in text and "3.75 rad/s" not in text
    with pytest.raises(reference_model.ReferenceModelError) as info:
        reference_model.simulate(sc)
    err = info.value
    assert err.t_s > t_cross
    assert "modal deflection exceeded 50% of its boom's length" in str(err)
    n_q = 2 * reference_model.options_of(sc).modes_per_direction  # one flexible boom, v and w
    a = err.state[7 : 7 + n_q]  # the state [q, omega, a, adot] at the failure
    assert np.abs(a).max() > DEFLECTION_LIMIT_FRACTION * b.total_length_m
    last = err.partial.boom1_tip_v_m.to_numpy()
    assert np.abs(last).max() > 5.0 * correct_peak
    assert err.partial.t_s.iloc[-1] < err.t_s <= err.partial.t_s.iloc[-1] + sc.output.step_s + 1e-9


# --------------------------------------------------------------------------- centrifugal stiffening
def _zero_crossing_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Angular frequency from the mean spacing of the upward zero crossings (linearly interpolated)."""
    k = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    tc = t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])
    return 2.0 * math.pi * (len(tc) - 1) / (tc[-1] - tc[0])


def rotating_cantilever_flap(speed: float, terms: int = 300) -> float:
    """The exact first flapping frequency mu = omega / sqrt(EI / rho L^4) of a uniform Euler-Bernoulli cantilever
    rotating about its root (hub radius 0) at the non-dimensional speed lambda = Omega / sqrt(EI / rho L^4).

    In x = s / L the mode obeys w_xxxx - (lambda^2 / 2) ((1 - x^2) w_x)_x = mu^2 w (the centrifugal tension
    rho Omega^2 (L^2 - s^2) / 2), clamped at x = 0 (w = w_x = 0) and free at x = 1 (w_xx = 0, and w_xxx = 0 since
    the tension vanishes there). Frobenius: w = sum a_n x^n with a_0 = a_1 = 0 and
    (n+4)(n+3)(n+2)(n+1) a_(n+4) = (lambda^2 / 2) ((n+2)(n+1) a_(n+2) - n(n+1) a_n) + mu^2 a_n, an entire series;
    mu is the first root of the 2 x 2 determinant of the free-end conditions on the solutions of (a_2, a_3) =
    (1, 0) and (0, 1), bracketed on a 0.01 grid and refined by Brent's method (Wright et al. 1982 solve the same
    problem by the same method)."""
    lam2 = speed * speed

    def det(mu: float) -> float:
        ends = []
        for a2, a3 in ((1.0, 0.0), (0.0, 1.0)):
            a = [0.0] * (terms + 4)
            a[2], a[3] = a2, a3
            for n in range(terms):
                a[n + 4] = (0.5 * lam2 * ((n + 2) * (n + 1) * a[n + 2] - n * (n + 1) * a[n]) + mu * mu * a[n]) / (
                    (n + 4) * (n + 3) * (n + 2) * (n + 1)
                )
            w_xx = sum(n * (n - 1) * a[n] for n in range(2, terms + 4))
            w_xxx = sum(n * (n - 1) * (n - 2) * a[n] for n in range(3, terms + 4))
            ends.append((w_xx, w_xxx))
        return ends[0][0] * ends[1][1] - ends[0][1] * ends[1][0]

    lo, f_lo = 1.0, det(1.0)
    while True:
        hi = lo + 0.01
        f_hi = det(hi)
        if f_lo * f_hi < 0.0:
            return brentq(det, lo, hi, xtol=1e-14, rtol=1e-15)
        lo, f_lo = hi, f_hi


def test_exact_rotating_cantilever_table_and_southwell():
    """The rotating-cantilever eigenvalue above reproduces the published exact table (Wright et al. 1982, first
    flapping mode at lambda = 0 .. 12) to its four decimals, and is converged in the series (150 and 300 terms agree
    to 1e-12). At the rate of the stiffening test below (Omega = 3 rad/s on the Kane beam: lambda = 2.7775) it gives
    flap 5.00860 rad/s and lead-lag sqrt(omega_flap^2 - Omega^2) = 4.01074 rad/s (the in-plane equation has the
    extra -rho Omega^2 v), and Southwell's omega^2 = omega_0^2 + 1.193 Omega^2 (lag: 0.193) is 0.147 % (flap) and
    0.229 % (lag) above them: not "within 0.2 %", as the test used to say, which is why the models are now judged
    against the exact values."""
    for k, published in enumerate(WRIGHT_1982_FLAP):
        assert rotating_cantilever_flap(float(k)) == pytest.approx(published, abs=6e-5), k
    unit = math.sqrt(14000.0 / (1.2 * 10.0**4))  # sqrt(EI / rho L^4) of the Kane beam
    lam = 3.0 / unit
    assert lam == pytest.approx(2.7775, abs=1e-4)
    mu = rotating_cantilever_flap(lam)
    assert abs(rotating_cantilever_flap(lam, terms=150) - mu) < 1e-12
    flap, lag = mu * unit, math.sqrt(mu * mu - lam * lam) * unit
    assert flap == pytest.approx(5.00860, abs=1e-5) and lag == pytest.approx(4.01074, abs=1e-5)
    omega0_sq = (BETA1**2 * unit) ** 2
    southwell_flap = math.sqrt(omega0_sq + SOUTHWELL_K1 * 9.0) / flap - 1.0
    southwell_lag = math.sqrt(omega0_sq + (SOUTHWELL_K1 - 1.0) * 9.0) / lag - 1.0
    assert southwell_flap == pytest.approx(1.47e-3, abs=1e-5) and southwell_lag == pytest.approx(2.29e-3, abs=1e-5)


@pytest.mark.parametrize("model", ["reference", "exudyn"])
def test_constant_rate_stiffening_matches_the_exact_rotating_beam(model):
    """A 10 m cantilever on a hub driven at a constant Omega = 3 rad/s (Omega / sqrt(EI / rho L^4) = 2.78), released
    from a 1 % first-mode deflection in both planes: the flapping (out-of-plane) and lead-lag (in-plane) frequencies
    against the exact eigenvalues of the rotating cantilever (rotating_cantilever_flap; lag^2 = flap^2 - Omega^2).
    Tolerance 0.3 %: the frequency read from ~12 zero crossings of a signal that carries the higher modes and the
    1 % amplitude's nonlinearity (measured: reference at 4 modes 0.00 % and +0.003 %, Exudyn at 8 elements -0.01 %
    and -0.05 %); Southwell's approximation would be 0.15 % and 0.23 % off, the omitted stiffening 30 % (flap) and
    10 % (lag)."""
    sc = _with_drive(
        {"axis": [0.0, 0.0, 1.0], "t_s": [0.0, 1.0], "rate_radps": [3.0, 3.0]},
        output={"duration_s": 16.0, "step_s": 0.01},
    )
    data = dict(sc.raw)
    data["booms"] = [dict(data["booms"][0], tip_v_initial_fraction=0.01, tip_w_initial_fraction=0.01)]
    if model == "reference":
        data["reference"] = {"modes_per_direction": 4}
    sc = Scenario.from_dict(data)
    df = (reference_model if model == "reference" else exu_sim).simulate(sc)
    t = df.t_s.to_numpy()
    W = 3.0
    unit = math.sqrt(14000.0 / (1.2 * 10.0**4))
    exact_flap = rotating_cantilever_flap(W / unit) * unit
    flap = _zero_crossing_frequency(t, df.boom1_tip_w_m.to_numpy())
    lag = _zero_crossing_frequency(t, df.boom1_tip_v_m.to_numpy())
    assert flap == pytest.approx(exact_flap, rel=3e-3)
    assert lag == pytest.approx(math.sqrt(exact_flap**2 - W * W), rel=3e-3)


# --------------------------------------------------------------------------- extrusion from a rotating base
def test_extrusion_from_rotating_base_models_agree():
    """A beam extruded at 1 m/s from a base turning at 2 rad/s (after Banerjee & Kane 1989), both models: the Coriolis
    load 2 rho Omega U bends it in the plane of rotation during the extrusion, and the stop at 10 m (t = 8 s) starts
    a free vibration of ~0.4 m. The models agree to 5 % of the peak tip deflection (measured 2.5 %, 10 mm: element
    births against the modes of the deployed length; the scenario's criterion is the default 10 % normalized),
    follow the same length and the same prescribed hub angle."""
    sc = _library("literature_extrusion_rotating_base_1p0")
    ref, exu = reference_model.simulate(sc), exu_sim.simulate(sc)
    v_ref, v_exu = ref.boom1_tip_v_m.to_numpy(), exu.boom1_tip_v_m.to_numpy()
    peak = np.abs(v_ref).max()
    assert 0.2 < peak < 0.8
    assert np.abs(v_ref - v_exu).max() < 0.05 * peak
    assert np.abs(ref.boom1_length_m.to_numpy() - exu.boom1_length_m.to_numpy()).max() < 1e-9
    assert np.abs(np.unwrap(ref.pitch_rad.to_numpy()) - np.unwrap(exu.pitch_rad.to_numpy())).max() < 1e-6


# --------------------------------------------------------------------------- gravity, a skewed axis, a light hub
def test_driven_hub_with_gravity_skew_axis_light_hub_deploying_models_agree():
    """The extrusion at 1 m/s with everything a driven hub meets in a spacecraft: gravity on in a 500 km orbit, a
    skewed drive axis (0.3, 1, 0.2) at 0.5 rad/s, a 30 deg initial roll, the boom attached off the hub CM, and a
    light (50 kg) hub that the boom's reaction moves. Both models follow the prescribed attitude (the angles against
    the orbital frame agree to 1e-8 rad: the constraint and the prescription are the same), the tips agree to 5 %
    of their peak (measured 2.3 % in v, 2.6 % in w) and the angular momentum to 1 % of |H| (measured 0.3 %). The
    Exudyn model's linear-momentum restoration after its element splits keeps the system CM on the orbit point
    (measured 0.25 mm, against 3.5 m of boom reach change; a restoration that also turned the hub would fight the
    drive)."""
    sc = _library(
        "literature_extrusion_rotating_base_1p0",
        [
            "orbit.gravity=true",
            "orbit.perigee_altitude_m=5e5",
            "hub.mass_kg=50.0",
            "hub.inertia_kgm2=[10.0, 10.0, 10.0]",
            "hub_drive.axis=[0.3, 1.0, 0.2]",
            "hub_drive.rate_radps=[0.5, 0.5]",
            "booms.1.normal=[0.0, 1.0, 0.0]",
            "booms.1.attach_m=[0.3, 0.0, 0.1]",
            "initial.roll_deg=30.0",
        ],
    )
    assert {"driven_hub", "gravity_gradient_on_booms", "deployment"} <= required_capabilities(sc)
    ref, exu = reference_model.simulate(sc), exu_sim.simulate(sc)
    for angle in ("roll_rad", "yaw_rad", "pitch_rad"):
        assert np.abs(ref[angle].to_numpy() - exu[angle].to_numpy()).max() < 1e-8
    for tip in ("boom1_tip_v_m", "boom1_tip_w_m"):
        peak = np.abs(ref[tip].to_numpy()).max()
        assert peak > 0.05
        assert np.abs(ref[tip].to_numpy() - exu[tip].to_numpy()).max() < 0.05 * peak
    H_ref = ref[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    H_exu = exu[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert np.abs(H_ref - H_exu).max() < 0.01 * np.linalg.norm(H_ref, axis=1).max()
    assert exu.exu_cm_offset_m.abs().max() < 1e-3


@pytest.mark.exudyn
def test_literature_suite_validates_at_coarse_setting(tmp_path):
    """The literature problems (Kane's spin-up, the extrusion from a rotating base at two rates) and the six-boom
    general configuration over its first 450 s (suite ``literature-coarse``) run in both models and meet their own
    criteria (reasons in the TOMLs; nothing relaxed for the coarse run but the six-boom frequency, optional there
    with its reason). The six-boom window holds the damper start at 100 s and the stops at 360 and 380 s, where a
    rate-jump reaction on the wrong body (the whole model instead of the hub, as Exudyn had it) left the tips
    20-60x too small: this is the CI check of that."""
    pytest.importorskip("exudyn")
    import json

    from comparisons.cli import main
    from scenarios.suites import suite

    out = tmp_path / "literature"
    args = ["--out", str(out), "--no-recording", "--no-plots", "--quiet", "--workers", "0"]
    rc = main(["validate", "--suite", "literature-coarse", *args])
    results = json.loads((out / "metrics.json").read_text())["scenarios"]
    assert set(results) == {e.name for e in suite("literature-coarse")}
    failed = {n: (r["verdict"], r["worst_channel"], r["error"]) for n, r in results.items() if r["verdict"] != "pass"}
    assert not failed and rc == 0


# --------------------------------------------------------------------------- deviations from the published beam
def test_kane_beam_deviations_are_as_stated(kane_runs):
    """The library's Kane beam deviates from some reproductions of the paper in two numbers, which the scenarios and
    docs/literature.md state with their effect: rho A = 1.2 kg/m against 2766.67 kg/m^3 x 4e-4 m^2 = 1.1067 kg/m
    (the reference model's peak tip deflection is then 7.9 % smaller: 0.530 against 0.575 m; stated as 'about 8 %',
    checked to 7-9 %), and the Exudyn cables' EA = 1e7 N against the beam's E A = 7e10 Pa x 4e-4 m^2 = 2.8e7 N
    (Exudyn runs at 2.8e7 N too and its tip moves by 0.16 mm, 0.03 % of the peak: checked below 0.1 %)."""
    sc, ref, exu = kane_runs
    light = reference_model.simulate(_library("literature_kane_spinup", ["booms.1.density_kgpm=1.106668"]))
    peak, peak_light = np.abs(ref.boom1_tip_v_m.to_numpy()).max(), np.abs(light.boom1_tip_v_m.to_numpy()).max()
    assert 0.07 < 1.0 - peak_light / peak < 0.09
    stiff = exu_sim.simulate(_library("literature_kane_spinup", ["exudyn.axial_stiffness_N=2.8e7"]))
    assert np.abs(stiff.boom1_tip_v_m.to_numpy() - exu.boom1_tip_v_m.to_numpy()).max() < 1e-3 * peak
    for name in ("literature_kane_spinup", "literature_kane_spinup_no_stiffening"):
        text = read_toml(library_paths()[name])["assumptions"]
        assert "1.1067 kg/m" in text and "2.8e7 N" in text and "about 8 %" in text, name
