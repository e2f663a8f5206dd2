"""The compiled integrators of the reference model (``reference_model/integrators/``): Radau IIA (``radau5.py``,
``method = "radau5"``) and Dormand-Prince 5(4) (``dopri5.py``, ``method = "dopri5"``).

Their right-hand side is the reference model itself (``kernel.model_rhs``; numba caches an integrator only with a
fixed right-hand side), so the closed-form and stiff test problems are scenarios of the model with known solutions.
"""

from __future__ import annotations

import numpy as np
import pytest

import scenarios
from reference_model import ReferenceModelError, integrators, kernel, linalg, simulate
from reference_model.initial import initial_state
from reference_model.integrators import radau5
from reference_model.method import resolve_method, stiffness_ratio
from reference_model.model import ReferenceModel
from reference_model.options import options_of


def _fixed_step_run(model: ReferenceModel, y0: np.ndarray, t_end: float, h: float, method="radau5") -> np.ndarray:
    state = integrators.IntegratorState()
    atol = np.full(model.n_y, 1e-12)
    status, _, t, y = integrators.integrate(
        method, model.arrays, 0.0, y0, t_end, np.array([t_end]), 1e-12, atol, state, max_step=h, fixed=True
    )
    assert status == integrators.OK and t == t_end
    return y


@pytest.mark.parametrize("method", ["radau5", "dopri5"])
def test_fixed_step_order_five_on_torque_free_body(method):
    """Convergence order: the torque-free axisymmetric body (booms locked, gravity off) has the closed-form solution
    omega_z = const, omega_x + i omega_y = (omega_x0 + i omega_y0) exp(i lambda t), lambda = (I_z - I_t) omega_z / I_t
    (I from the model's own mass matrix). Constant steps h = T/8 ... T/32 over T = 40 s (about one nutation period):
    the fitted slope of log(error) against log(h) is order 5, of Radau IIA and of Dormand-Prince's propagated
    solution (accepted 4.6-5.6: the fit over a factor 4 in h still sees the next error term; order 3 or 4 would give
    those)."""
    sc = scenarios.load("analytic_torque_free_axisymmetric")
    model = ReferenceModel(sc, options_of(sc))
    y0 = initial_state(model)
    J = model.assemble(0.0, y0)[0][:3, :3]
    It, Iz = J[0, 0], J[2, 2]
    assert J[1, 1] == pytest.approx(It) and abs(J[0, 1]) < 1e-9 * It
    w0 = y0[4:7]
    t_end = 40.0
    lam = (Iz - It) / It * w0[2]
    exact_t = (w0[0] + 1j * w0[1]) * np.exp(1j * lam * t_end)
    hs = np.array([t_end / 8, t_end / 16, t_end / 32])
    errors = []
    for h in hs:
        w = _fixed_step_run(model, y0, t_end, h, method)[4:7]
        errors.append(abs(w[0] + 1j * w[1] - exact_t) + abs(w[2] - w0[2]))
    slope = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert 4.6 < slope < 5.6, (slope, errors)


def test_stiff_cantilever_stays_bounded_where_explicit_fails():
    """Stability: one boom clamped to a 1e9 kg hub (gravity off), EI = 1e8 N m^2, 10 m: bending frequencies
    2.3e3 and 1.5e4 rad/s. With constant steps of 0.01 s (h omega = 23 and 146) Radau IIA (L-stable: |R(i y)| < 1,
    R(inf) = 0) keeps the modal amplitudes below their initial 1 % tip deflection, while the classical explicit
    Runge-Kutta method of order 4 (stable only for h omega < 2.8) on the same right-hand side and steps grows them by
    more than 1e10 within 20 steps."""
    sc = scenarios.load("analytic_cantilever_modes", ["booms.*.bending_stiffness_Nm2=1e8", "output.duration_s=1"])
    model = ReferenceModel(sc, options_of(sc))
    y0 = initial_state(model)
    a0 = np.abs(y0[7 : 7 + model.n_q]).max()
    h, n = 0.01, 20
    y = _fixed_step_run(model, y0, n * h, h)
    assert np.all(np.isfinite(y)) and np.abs(y[7 : 7 + model.n_q]).max() <= a0
    z = y0.copy()
    with np.errstate(all="ignore"):
        for k in range(n):  # RK4 on the same right-hand side
            t = k * h
            k1 = kernel.model_rhs(t, z, model.arrays)
            k2 = kernel.model_rhs(t + h / 2, z + h / 2 * k1, model.arrays)
            k3 = kernel.model_rhs(t + h / 2, z + h / 2 * k2, model.arrays)
            k4 = kernel.model_rhs(t + h, z + h * k3, model.arrays)
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            if not np.all(np.isfinite(z)):
                break
    assert not np.all(np.isfinite(z)) or np.abs(z[7 : 7 + model.n_q]).max() > 1e10 * a0


CASES = [
    # (scenario, overrides): flexible spinning deployment through the 50 s stop of booms 2 and 4; a rigid deploying
    # gravity-gradient case; a fixed flexible one
    ("spin_deploy_flexible", ["output.duration_s=60"]),
    ("gg_roll_impulse_deploying_rigid", ["output.duration_s=1500"]),
    ("gg_pitch_impulse_fixed_flexible", ["output.duration_s=1500"]),
]


@pytest.mark.parametrize("method", ["radau5", "dopri5"])
@pytest.mark.parametrize("name,overrides", CASES)
def test_compiled_methods_agree_with_lsoda(name, overrides, method):
    """Agreement with LSODA on library scenarios at the scenario's tolerances (rtol 1e-8, atol 1e-7 m on
    deflections): both are accurate to about the tolerance per step, and their difference accumulates over the ~1e3
    steps, so attitude and rates are compared to 2e-5 of their largest value and boom tips to 1e-3 of theirs (the tip
    tolerance atol = 1e-7 m is ~1e-5 of tips of 0.01-0.06 m, and tip vibrations above it are resolved, not
    smoothed). Both are far inside the 3 significant digits the paper claims print (5e-3 relative half-unit)."""
    a = simulate(scenarios.load(name, [*overrides, f"reference.method={method}"]))
    b = simulate(scenarios.load(name, [*overrides, "reference.method=LSODA"]))
    assert a.attrs["model_settings"]["method_used"] == method
    assert b.attrs["model_settings"]["method_used"] == "LSODA"
    assert np.array_equal(a.t_s.to_numpy(), b.t_s.to_numpy())
    for col in ["roll_rad", "yaw_rad", "pitch_rad", "omega_x_radps", "omega_y_radps", "omega_z_radps"]:
        ref = np.abs(b[col]).max()
        assert np.abs(a[col] - b[col]).max() <= 2e-5 * ref + 1e-12, col  # + roundoff of channels that stay ~0
    for col in [c for c in b.columns if c.startswith("boom") and "_tip_" in c]:
        ref = np.abs(b[col]).max()
        if ref > 0:
            assert np.abs(a[col] - b[col]).max() <= 1e-3 * ref, col


@pytest.mark.parametrize("method", ["radau5", "dopri5"])
def test_compiled_methods_conserve_angular_momentum_in_spinning_deployment(method):
    """Gravity off, flexible booms deploying on a spinning hub, through the rate jump at 50 s (booms 2 and 4
    stop): the system angular momentum about its CM is constant in inertial axes. Measured drift 1e-11 (radau5) and
    3e-11 (dopri5) of |H|, bounded at 1e-8: an integrator stage at the end of the interval before the stop that saw
    the stopped booms' rate (the profile is right-continuous) jumped H by 7e-7 (radau5) and 1.4e-6 (dopri5) there,
    before the kernel took the interval's own piece at its ends (kernel.profile_length_rate)."""
    overrides = ["orbit.gravity=false", "output.duration_s=70", f"reference.method={method}"]
    sc = scenarios.load("spin_deploy_flexible", overrides)
    df = simulate(sc)
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    assert np.abs(H - H[0]).max() <= 1e-8 * np.linalg.norm(H[0])


@pytest.mark.parametrize("method", ["radau5", "dopri5"])
def test_compiled_divergence_raises_with_partial(method):
    """Failure behaviour as with LSODA: the diverging roll case (a gravity-gradient unstable inertia, a large roll
    rate, foreshortening off) stops with ReferenceModelError naming the boom, with t_s and the rows before it."""
    overrides = [
        'attitude.convention="roll_x0_yaw_y_pitch_z"',
        "hub.inertia_kgm2=[1535.0, 18.0, 1535.0]",
        "initial.roll_rate_thetadot=1000",
        "reference.foreshortening=false",
        "output.duration_s=600",
        f"reference.method={method}",
    ]
    sc = scenarios.load("gg_roll_impulse_fixed_flexible", overrides)
    with pytest.raises(ReferenceModelError, match=r"boom \d .*at t = \d+\.\d+ s") as info:
        simulate(sc)
    exc = info.value
    assert 0.0 < exc.t_s < 600.0
    assert exc.partial is not None and len(exc.partial) > 0
    assert exc.partial.t_s.iloc[-1] < exc.t_s


def test_auto_method_follows_stiffness_spin_and_frequency_spread():
    """``method = "auto"``: radau5 when the stiffness ratio (radians turned by the stiffest modelled bending mode over
    the run) exceeds AUTO_STIFFNESS_RATIO; else dopri5 when the hub's initial inertial rate is AUTO_SPIN_RATE_THETADOT
    orbital rates or more; else radau5 when the modelled frequency spread (beta_n / beta_1)^2 reaches
    AUTO_FREQUENCY_SPREAD (4 modes: 34.4, 2 modes: 6.3; against the cantilever roots to the 8 digits written here, so
    1e-7); else LSODA, and LSODA for rigid scenarios (ratio 0). The library's cases fall on each branch."""
    from reference_model.method import (
        AUTO_FREQUENCY_SPREAD,
        AUTO_SPIN_RATE_THETADOT,
        AUTO_STIFFNESS_RATIO,
        frequency_spread,
        spin_rate_ratio,
    )

    rigid = scenarios.load("gg_pitch_impulse_fixed_rigid")
    assert stiffness_ratio(rigid, options_of(rigid)) == 0.0 and resolve_method(rigid, options_of(rigid)) == "LSODA"
    two_modes, four_modes = scenarios.load("gg_tip_planar_antisymmetric"), scenarios.load("gg_roll_rate_0p5")
    assert frequency_spread(options_of(two_modes)) == pytest.approx((4.6940911 / 1.8751041) ** 2, rel=1e-7)
    assert frequency_spread(options_of(four_modes)) == pytest.approx((10.9955407 / 1.8751041) ** 2, rel=1e-7)
    spin = scenarios.load("spin_deploy_flexible")  # 0.1 rad/s relative to the orbital frame, plus theta'
    assert spin_rate_ratio(spin) == pytest.approx(0.1 / spin.orbit.kepler.true_anomaly_rate_radps(0.0) + 1.0)
    expected = {
        "analytic_spin_deploy_stiff": "radau5",  # stiff booms, spinning
        "spin_deploy_flexible": "dopri5",
        "spin_deploy_roll_yaw_impulse": "dopri5",
        "gg_roll_rate_0p5": "radau5",  # librating, 4 modes
        "gg_pitch_impulse_deploying_flexible": "LSODA",  # librating, 2 modes
    }
    for name, method in expected.items():
        sc = scenarios.load(name)
        opts = options_of(sc)
        ratio, spin = stiffness_ratio(sc, opts), spin_rate_ratio(sc)
        rule = ("radau5" if ratio > AUTO_STIFFNESS_RATIO else "dopri5" if spin >= AUTO_SPIN_RATE_THETADOT
                else "radau5" if frequency_spread(opts) >= AUTO_FREQUENCY_SPREAD else "LSODA")  # fmt: skip
        assert resolve_method(sc, opts) == rule == method, name
    explicit = scenarios.load("analytic_spin_deploy_stiff", ["reference.method=BDF"])
    assert resolve_method(explicit, options_of(explicit)) == "BDF"
    # a driven hub integrates its modal coordinates with LSODA whatever the free-hub rule would pick (4 modes: radau5)
    driven = scenarios.load("literature_kane_spinup", ["reference.modes_per_direction=4"])
    assert frequency_spread(options_of(driven)) >= AUTO_FREQUENCY_SPREAD
    assert resolve_method(driven, options_of(driven)) == "LSODA"


def test_each_guarded_module_names_every_module_it_compiles_in():
    """numba keys a cached function on its own file only, and a compiled function compiles the compiled functions it
    calls into itself: model_rhs the linear algebra, the integrators the kernel and their common part. Each module
    whose cached functions call another module's lists it, and what that one compiles in, in ``COMPILED_IN`` (its
    import-time guard, reference_model/jit_cache.py), and the functions the integrators run are among the guarded."""
    import importlib
    import pkgutil
    import sys

    import reference_model
    from reference_model import jit_cache

    names = [m.name for m in pkgutil.walk_packages(reference_model.__path__, "reference_model.")]
    modules = [importlib.import_module(n) for n in names]

    def compiled_in(module) -> set:
        out = set()
        for f in jit_cache.cached_functions(vars(module)):
            owner = sys.modules[f.py_func.__module__]
            if owner is not module:
                out |= {owner} | compiled_in(owner)
        return out

    guarded = 0
    for module in modules:
        needed = compiled_in(module)
        if needed:
            assert set(module.COMPILED_IN) == needed, module.__name__
            guarded += 1
    assert guarded == 4  # kernel, integrators.common, radau5, dopri5
    assert {radau5.radau_iia, radau5.fd_jacobian} <= set(jit_cache.cached_functions(vars(radau5)))
    assert kernel.model_rhs in jit_cache.cached_functions(vars(kernel))
    assert integrators.dopri5.dormand_prince in jit_cache.cached_functions(vars(integrators.dopri5))


_GUARD_DEP = """
from reference_model.jit_cache import njit


@njit(cache=True)
def value():
    return {value}
"""
_GUARD_USER = """
from reference_model.jit_cache import flush_if_changed, njit
from guarded import dep


@njit(cache=True)
def twice():
    return 2.0 * dep.value()


@njit(cache=True)
def thrice():
    return 3.0 * dep.value()


{guard}
"""


def test_cache_compiled_against_a_changed_module_is_flushed(tmp_path):
    """The guard in a fresh numba cache: a package whose two cached functions compile another module's function in.
    Unchanged, the second process loads both from the cache (the current hash flushes nothing); after an edit of the
    other module an unguarded copy still runs the old code from its cache (numba's behaviour the guard exists for),
    while the guarded module, whose stored hash is now stale, flushes every cached function and recompiles against
    the new code, and records the current hash."""
    import hashlib
    import os
    import subprocess
    import sys
    from pathlib import Path

    pkg = tmp_path / "guarded"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "dep.py").write_text(_GUARD_DEP.format(value="1.0"))
    (pkg / "user.py").write_text(_GUARD_USER.format(guard='flush_if_changed(globals(), "user", [dep])'))
    (pkg / "unguarded.py").write_text(_GUARD_USER.format(guard=""))
    root = Path(__file__).resolve().parents[2]
    env = dict(
        os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=os.pathsep.join([str(tmp_path), str(root)])
    )
    code = (
        "from guarded import unguarded, user\n"
        "print(user.twice(), user.thrice(), unguarded.twice(),"
        " sum(user.twice.stats.cache_hits.values()) + sum(user.thrice.stats.cache_hits.values()))"
    )

    def run() -> list[float]:
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        return [float(v) for v in out.stdout.split()]

    assert run() == [2.0, 3.0, 2.0, 0]  # compiled, cached, hash recorded
    assert run() == [2.0, 3.0, 2.0, 2]  # both loaded from the cache: nothing flushed
    (pkg / "dep.py").write_text(_GUARD_DEP.format(value="50.0"))
    assert run() == [100.0, 150.0, 2.0, 0]  # flushed and recompiled; the unguarded copy is stale
    stamps = list((tmp_path / "cache").rglob("user.deps.sha256"))
    assert len(stamps) == 1
    assert stamps[0].read_text() == hashlib.sha256((pkg / "dep.py").read_bytes()).hexdigest()


def test_spd_solve_against_lapack_and_on_a_matrix_that_is_not_positive_definite():
    """The mass-matrix solve (Cholesky) against LAPACK on a random SPD matrix spanning 12 decades of scale (the
    clamped-root cases: hub 1e12 kg m^2, modal masses ~0.1 kg), relative residual 1e-14 (backward stability: a few
    eps times the condition of the scaled matrix); a symmetric indefinite matrix takes the LU fallback and still
    solves (residual 1e-12)."""
    rng = np.random.default_rng(3)
    n = 35
    B = rng.standard_normal((n, n))
    D = np.diag(10.0 ** rng.uniform(-1, 11, n))
    A = np.sqrt(D) @ (B @ B.T + n * np.eye(n)) @ np.sqrt(D)
    b = rng.standard_normal(n)
    x = linalg.spd_solve(A.copy(), b)
    assert np.linalg.norm(A @ x - b) <= 1e-14 * np.linalg.norm(A) * np.linalg.norm(x)
    S = B + B.T  # symmetric, indefinite
    x = linalg.spd_solve(S.copy(), b)
    np.testing.assert_allclose(S @ x, b, atol=1e-12 * np.abs(b).max() * np.linalg.cond(S))


@pytest.mark.parametrize("n_q", [0, 4, 32])
def test_reduced_newton_solve_solves_the_full_system(n_q):
    """The Newton matrices reduced by the modal coordinates (a' = adot exactly, RADAU5's second-order structure)
    solve the full ``(gamma I - J) x = b`` for the real and the complex gamma of a step: random J with the model's
    exact a-rows, residual 1e-14 relative (rounding of a 39-row LU, a few hundred eps at most)."""
    rng = np.random.default_rng(7)
    n = kernel.N_RIGID + 2 * n_q
    J = rng.standard_normal((n, n))
    J[kernel.N_RIGID : kernel.N_RIGID + n_q] = 0.0
    J[kernel.N_RIGID : kernel.N_RIGID + n_q, kernel.N_RIGID + n_q :] = np.eye(n_q)
    h = 0.03
    Lr, pr, Lc, pc, Ja = radau5.newton_matrices(J, h)
    for LU, piv, gamma, b in (
        (Lr, pr, radau5.MU_REAL / h, rng.standard_normal(n)),
        (Lc, pc, radau5.MU_COMPLEX / h, rng.standard_normal(n) + 1j * rng.standard_normal(n)),
    ):
        x = radau5.newton_solve(LU, piv, Ja, gamma, b)
        assert np.linalg.norm((gamma * np.eye(n) - J) @ x - b) <= 1e-14 * np.linalg.norm(b)


@pytest.mark.parametrize("value", ["1", "nan", "'dopri5; rm -rf /'", "'DOPRI5'", "['dopri5']"])
def test_method_refuses_hostile_values_naming_the_key(value):
    """``reference.method`` takes one of its documented names only: a number, NaN, a name with shell characters, the
    wrong case or a list is refused before t = 0, the error naming the key (the CLI's check of the model tables
    turns it into exit 2: tests/comparisons/test_converged.py)."""
    sc = scenarios.load("spin_deploy_flexible", [f"reference.method={value}"])
    with pytest.raises(scenarios.ScenarioError, match=r"reference\.method"):
        simulate(sc)


@pytest.mark.parametrize("method", ["radau5", "dopri5"])
def test_compiled_methods_refuse_a_driven_hub_naming_the_key(method):
    """The compiled integrators take the free hub's state only: with a ``[hub_drive]`` the run stops at t = 0 with
    ReferenceModelError naming reference.method and the methods that a driven hub takes, no row written."""
    sc = scenarios.load("literature_kane_spinup", [f"reference.method={method}"])
    with pytest.raises(ReferenceModelError, match=rf"reference\.method: {method} integrates the free hub only") as info:
        simulate(sc)
    assert info.value.t_s == 0.0 and info.value.partial is None


@pytest.mark.parametrize("method", ["Radau", "BDF", "DOP853", "RK45"])
@pytest.mark.parametrize("name,overrides", [("spin_deploy_flexible", ["output.duration_s=10"]),
                                            ("literature_kane_spinup", ["output.duration_s=10"])])  # fmt: skip
def test_scipy_methods_agree_with_lsoda(name, overrides, method):
    """Every scipy method ``[reference] method`` offers runs the free hub (the spinning deployment, through the
    booms' start) and the driven hub (the Kane spin-up), records itself as ``method_used``, and agrees with LSODA
    at the scenario's tolerances: attitude and rates to 2e-5 of their largest value, boom tips to 1e-3 of theirs,
    as the compiled methods (measured on the spinning deployment: 1e-4 of the tips at most)."""
    a = simulate(scenarios.load(name, [*overrides, f"reference.method={method}"]))
    b = simulate(scenarios.load(name, [*overrides, "reference.method=LSODA"]))
    assert a.attrs["model_settings"]["method_used"] == method
    assert np.array_equal(a.t_s.to_numpy(), b.t_s.to_numpy())
    for col in ["roll_rad", "yaw_rad", "pitch_rad", "omega_x_radps", "omega_y_radps", "omega_z_radps"]:
        assert np.abs(a[col] - b[col]).max() <= 2e-5 * np.abs(b[col]).max() + 1e-12, col
    for col in [c for c in b.columns if c.startswith("boom") and "_tip_" in c]:
        assert np.abs(a[col] - b[col]).max() <= 1e-3 * np.abs(b[col]).max() + 1e-12, col


def test_offsets_off_is_the_model_of_booms_attached_at_the_hub_cm():
    """``offsets = false`` attaches every boom at the hub CM: the run is bit for bit the run of the same scenario
    with every ``attach_m`` zero (the skewed, offset rigid booms of analytic_libration_offset_skew_booms), and not
    the run with the offsets (measured: pitch moves by 1.4e-4 rad of its 8.7e-3 rad amplitude over 2000 s)."""
    name, overrides = "analytic_libration_offset_skew_booms", ["output.duration_s=2000"]
    off = simulate(scenarios.load(name, [*overrides, "reference.offsets=false"]))
    zero = simulate(scenarios.load(name, [*overrides, "booms.*.attach_m=[0.0, 0.0, 0.0]"]))
    on = simulate(scenarios.load(name, overrides))
    for col in ("roll_rad", "yaw_rad", "pitch_rad", "H_x_Nms", "H_y_Nms", "H_z_Nms"):
        assert np.array_equal(off[col].to_numpy(), zero[col].to_numpy()), col
    assert not np.array_equal(off.pitch_rad.to_numpy(), on.pitch_rad.to_numpy())


def test_each_tolerance_reaches_the_integrator():
    """Each ``atol_*`` sets the absolute tolerance of its components of the state (quaternion, hub rates, modal
    amplitudes, modal rates): a hub-rate tolerance loosened to 1e-6 rad/s changes the spinning deployment's
    history, within what it allows (measured 3.7e-8 of omega_z over 10 s, bounded at 1e-4)."""
    from reference_model.steppers import atol_vector

    sc = scenarios.load("spin_deploy_flexible", ["output.duration_s=10", "reference.atol_rate_radps=1e-6"])
    model = ReferenceModel(sc, options_of(sc))
    atol = atol_vector(model)
    opts = model.opts
    assert np.array_equal(atol[:4], np.full(4, opts.atol_attitude)) and np.all(atol[4:7] == 1e-6)
    assert np.all(atol[7 : 7 + model.n_q] == opts.atol_deflection_m)
    assert np.all(atol[7 + model.n_q :] == opts.atol_deflection_rate_mps)
    loose = simulate(sc)
    default = simulate(scenarios.load("spin_deploy_flexible", ["output.duration_s=10"]))
    assert not np.array_equal(loose.omega_z_radps.to_numpy(), default.omega_z_radps.to_numpy())
    assert np.abs(loose.omega_z_radps - default.omega_z_radps).max() <= 1e-4 * np.abs(default.omega_z_radps).max()
