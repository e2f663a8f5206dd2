"""The reference model with boom properties along the material (``[booms.distribution]``, ``[booms.taper]``).

docs/reference-model.md, section 10. The truths here are independent of the model: a cubic-Hermite finite-element
cantilever solved in this module (checked first against the uniform closed form and the published wedge and cone
coefficients), closed-form mass properties built from ``BoomSpec.material_moment_kgm`` (the exact integrals of
``scenarios/distribution.py``), Ritz integrals by adaptive quadrature, and the conservation of angular momentum.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.integrate import quad

import scenarios
from reference_model import simulate as reference_simulate
from reference_model.initial import initial_state
from reference_model.method import wave_constant
from reference_model.model import ReferenceModel
from reference_model.options import options_of
from reference_model.shapes import cantilever_beta, evaluate
from reference_model.timeline import material_step_times

RHO, EI, L = 0.023024, 7.85, 10.0  # analytic_cantilever_modes (RAE boom, 10 m)
BETA_L = (1.8751040687119611, 4.694091132974175, 7.854757438237613)


# ---------------------------------------------------------------------- the independent truth
def fe_frequencies(rho, stiffness, length: float, breaks=(), n_el: int = 200, count: int = 3) -> np.ndarray:
    """Natural frequencies (rad/s) of a clamped-free Euler-Bernoulli beam with density ``rho(s)`` and bending
    stiffness ``stiffness(s)`` (s from the clamp): cubic Hermite elements on a uniform mesh with extra nodes at
    ``breaks`` (so a step sits on a node), element matrices by a 6-point Gauss rule (exact for the cubic-Hermite
    mass with a linear density, and the stiffness with EI up to degree 9), and the dense generalised problem
    ``M q = (1 / omega^2) K q`` (``scipy.linalg.eigh``; solved for 1 / omega^2 since the lowest frequencies are
    then the best conditioned), on the beam scaled to unit length and unit root properties (200 elements give
    1e-9; 800 lose digits to round-off)."""
    rho0, EI0 = float(rho(np.zeros(1))[0]), float(stiffness(np.zeros(1))[0])
    x = np.unique(np.concatenate([np.linspace(0.0, 1.0, n_el + 1), np.asarray(breaks, dtype=float) / length]))
    nd = 2 * x.size
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    gp, gw = np.polynomial.legendre.leggauss(6)
    z = 0.5 * (gp + 1.0)
    for e in range(x.size - 1):
        h = x[e + 1] - x[e]
        w = 0.5 * gw * h
        s = x[e] + h * z
        N = np.stack([1 - 3 * z**2 + 2 * z**3, h * (z - 2 * z**2 + z**3), 3 * z**2 - 2 * z**3, h * (z**3 - z**2)], 1)
        B = np.stack([-6 + 12 * z, h * (-4 + 6 * z), 6 - 12 * z, h * (-2 + 6 * z)], 1) / h**2
        sl_ = slice(2 * e, 2 * e + 4)
        M[sl_, sl_] += (N * (w * rho(s * length) / rho0)[:, None]).T @ N
        K[sl_, sl_] += (B * (w * stiffness(s * length) / EI0)[:, None]).T @ B
    mu = sl.eigh(M[2:, 2:], K[2:, 2:], eigvals_only=True)  # clamp: the root's deflection and slope removed
    return np.sqrt(EI0 / rho0) / length**2 / np.sqrt(mu[::-1][:count])


def test_fe_truth_uniform_closed_form():
    """The FE truth against the uniform cantilever's beta_n L = 1.8751, 4.6941, 7.8548 (cos b cosh b = -1): 200
    elements agree to 1e-8 (cubic Hermite elements converge as h^4; the measured error is ~1e-9)."""
    omega = fe_frequencies(lambda s: np.full_like(s, RHO), lambda s: np.full_like(s, EI), L)
    beta = np.sqrt(omega) * (RHO * L**4 / EI) ** 0.25
    assert beta == pytest.approx(BETA_L, rel=1e-8)
    assert beta == pytest.approx([cantilever_beta(k) for k in (1, 2, 3)], rel=1e-8)


def test_fe_truth_published_tapered_cantilevers():
    """The FE truth against the published coefficients of tapered cantilevers, omega = lambda / L^2 sqrt(EI_0 /
    rho_0) with the root values: the wedge (width constant, depth linear to a sharp tip: rho ~ x, EI ~ x^3 with x
    from the tip; Kirchhoff 1879) lambda = 5.315, 15.207, and the cone (rho ~ x^2, EI ~ x^4) 8.719, 21.146
    (Blevins, Formulas for Natural Frequency and Mode Shape, 1979, beams of variable cross section). The tolerance
    is the published four to five digits."""
    one = 1.0
    wedge = fe_frequencies(lambda s: one - s, lambda s: (one - s) ** 3, one, count=2)
    cone = fe_frequencies(lambda s: (one - s) ** 2, lambda s: (one - s) ** 4, one, count=2)
    assert wedge == pytest.approx([5.315, 15.207], abs=6e-4)
    assert cone == pytest.approx([8.719, 21.146], abs=6e-4)


# ---------------------------------------------------------------------- the model's cantilevers
#: the booms of the frequency tests (fully deployed 10 m clamped booms): a linear taper, root 2x denser and 4x
#: stiffer than the tip; a mid-length step of both (the root half 2x denser, 4x stiffer); a mid-length step of the
#: density only (a harness on the root half)
CASES = {
    "taper": [
        f"booms.1.taper.density_tip_kgpm={RHO}",
        f"booms.1.taper.density_root_kgpm={2 * RHO}",
        f"booms.1.taper.bending_stiffness_tip_Nm2={EI}",
        f"booms.1.taper.bending_stiffness_root_Nm2={4 * EI}",
    ],
    "step": [
        "booms.1.distribution.material_coordinate_m=[0.0, 5.0, 5.0, 10.0]",
        f"booms.1.distribution.density_kgpm=[{RHO}, {RHO}, {2 * RHO}, {2 * RHO}]",
        f"booms.1.distribution.bending_stiffness_Nm2=[{EI}, {EI}, {4 * EI}, {4 * EI}]",
    ],
    "density_step": [
        "booms.1.distribution.material_coordinate_m=[0.0, 5.0, 5.0, 10.0]",
        f"booms.1.distribution.density_kgpm=[{RHO}, {RHO}, {2 * RHO}, {2 * RHO}]",
    ],
}


def _clamp(overrides: list[str], extra: tuple[str, ...] = ()) -> scenarios.Scenario:
    return scenarios.load("analytic_cantilever_modes", [*overrides, *extra])


def linearised(model: ReferenceModel, t: float = 0.0, condensed: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The in-plane (v) mass and stiffness matrices of the model's first boom, from the kernel's assembled data at
    rest (a = adot = omega = 0, gravity off): ``M_e = M_aa - M_aw M_ww^-1 M_wa`` (the hub's 1e12 kg m^2 rotation
    condensed out) and ``K = -df/da`` by central differences (f is linear in a at rest: the foreshortening terms
    are quadratic, so the differences are exact to round-off); ``condensed = False``: the plain block M_aa."""
    y = initial_state(model)
    y[4:] = 0.0
    M = model.assemble(t, y)[0]
    n = model.booms[0].n
    K = np.zeros((n, n))
    for k in range(n):
        yp, ym = y.copy(), y.copy()
        yp[7 + k] += 1e-3
        ym[7 + k] -= 1e-3
        K[:, k] = -(model.assemble(t, yp)[1][3 : 3 + n] - model.assemble(t, ym)[1][3 : 3 + n]) / 2e-3
    Me = M[3:, 3:] - M[:3, 3:].T @ np.linalg.solve(M[:3, :3], M[:3, 3:]) if condensed else M[3:, 3:]
    return Me[:n, :n], K


def model_frequencies(sc: scenarios.Scenario) -> np.ndarray:
    Me, K = linearised(ReferenceModel(sc, options_of(sc)))
    return np.sqrt(sl.eigh(K, Me, eigvals_only=True))


def truth_frequencies(sc: scenarios.Scenario, count: int = 3) -> np.ndarray:
    b = sc.booms[0]
    Lb = b.length_start_m
    breaks = [Lb - s for s in (b.distribution.breakpoints_m if b.distribution else ()) if 0.0 < s < Lb]
    return fe_frequencies(
        lambda s: b.property_at(Lb - s, "density_kgpm"),
        lambda s: b.property_at(Lb - s, "bending_stiffness_v_Nm2"),
        Lb,
        breaks=breaks,
        count=count,
    )


#: measured relative errors of the first two frequencies at N = 2, 4, 6, 8 modes (eigen basis) against the FE
#: truth, docs/reference-model.md section 10 (the bounds below are these with a margin of 1.5)
MEASURED = {
    "taper": ((5.0e-5, 1.6e-2), (1.3e-6, 2.2e-4), (1.6e-7, 1.6e-5), (3.9e-8, 2.6e-6)),
    "step": ((4.2e-2, 1.6e-1), (2.0e-2, 4.3e-2), (1.3e-2, 2.6e-2), (9.7e-3, 1.9e-2)),
    "density_step": ((2.1e-5, 5.4e-3), (7.3e-7, 7.5e-5), (9.1e-8, 8.1e-6), (1.9e-8, 1.8e-6)),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_frequencies_converge_in_modes(case):
    """Frequencies of the clamped 10 m boom with properties along the material, from the linearised mass and
    stiffness matrices the kernel assembles, against the FE truth, for N = 2, 4, 6, 8 modes per direction.

    Rayleigh-Ritz: every error is an upper bound (>= 0 within the truth's 1e-8) and falls monotonically with N.
    The rate is the basis's: the clamped-free eigenfunctions are smooth, so a taper converges fast (fitted slope
    of the first mode's error against N below -4; measured -5.2), a density step leaves only a jump in the fourth
    derivative of the mode (below -4; measured -5.0), and a stiffness step a jump in the curvature, which no smooth
    function reproduces (measured slope -1.0: 8 modes are still 1 % high; docs/reference-model.md section 10).
    """
    truth = truth_frequencies(_clamp(CASES[case]))
    errors = []
    for N in (2, 4, 6, 8):
        omega = model_frequencies(_clamp(CASES[case], (f"reference.modes_per_direction={N}",)))
        errors.append(omega[:2] / truth[:2] - 1.0)
    errors = np.array(errors)
    assert np.all(errors > -1e-8), errors
    assert np.all(np.diff(errors, axis=0) < 0.0), errors
    slope = np.polyfit(np.log([2, 4, 6, 8]), np.log(errors[:, 0]), 1)[0]
    assert slope < {"taper": -4.0, "density_step": -4.0, "step": -0.8}[case], (slope, errors)
    assert np.all(errors < 1.5 * np.array(MEASURED[case])), errors


def test_frequency_estimates_are_conservative():
    """The integrator's and the cost bound's frequency estimate, (beta_n / L)^2 sqrt(EI / rho) with
    ``options.wave_constant`` = sqrt(max EI / min rho) for a distribution, lies above the boom's modelled
    frequencies (so neither ``auto`` nor the bending-cycles bound under-resolves it); the mean properties do not
    (the taper's first frequency is above the mean-property estimate)."""
    for case, ov in CASES.items():
        sc = _clamp(ov, ("reference.modes_per_direction=4",))
        omega = model_frequencies(sc)
        b = sc.booms[0]
        estimate = (np.array([cantilever_beta(k) for k in range(1, 5)]) / L) ** 2 * wave_constant(b)
        assert np.all(omega <= estimate), (case, omega, estimate)
    b = _clamp(CASES["taper"]).booms[0]
    mean = (BETA_L[0] / L) ** 2 * np.sqrt(b.bending_stiffness_v_Nm2 / b.density_kgpm)
    assert model_frequencies(_clamp(CASES["taper"]))[0] > mean


# ---------------------------------------------------------------------- integrals against closed forms
def _partly_deployed(overrides: list[str], length: float, extra: tuple[str, ...] = ()) -> scenarios.Scenario:
    """The clamp with its 10 m of material deployed to ``length`` and held (the deployment starts after the run:
    U = 0 and the stowed material at the exit)."""
    return _clamp(
        overrides,
        (
            f"booms.1.length_start_m={length}",
            "booms.1.length_final_m=10.0",
            "booms.1.deploy_rate_mps=0.1",
            "booms.1.deploy_start_s=1000.0",
            *extra,
        ),
    )


#: quad reports round-off on the entries that nearly vanish (their absolute error is far below the bound)
@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("case", ["taper", "step"])
@pytest.mark.parametrize("length", [3.0, 5.0, 7.0])
def test_modal_integrals_against_adaptive_quadrature(case, length):
    """The kernel's modal mass and stiffness matrices of a partly deployed boom (its stations moving through xi =
    1 - sigma / L) against the Ritz integrals L int rho(L (1 - xi)) phi_j phi_k dxi and L^-3 int EI(L (1 - xi))
    phi_j'' phi_k'' dxi by adaptive quadrature (scipy.integrate.quad, split at the stations, 1e-13): the split
    Gauss rule integrates the piecewise-linear properties exactly, so they agree to 1e-12 relative (measured
    <= 4e-15: round-off of the Chebyshev series and the quadrature; CM shift off so M_aa is the boom's own)."""
    sc = _partly_deployed(CASES[case], length, ("reference.modes_per_direction=4", "reference.cm_shift=false"))
    Me, K = linearised(ReferenceModel(sc, options_of(sc)), condensed=False)
    b = sc.booms[0]
    n = 4
    cuts = sorted({0.0, 1.0, *[1.0 - s / length for s in b.distribution.breakpoints_m if s < length]})

    def integral(fn):
        return sum(quad(fn, a, c, epsabs=1e-15, epsrel=1e-13, limit=200)[0] for a, c in zip(cuts, cuts[1:]))

    def phi(x, k, order):
        return evaluate("eigen", n, np.array([x]), order)[0, k]

    Mt = np.zeros((n, n))
    Kt = np.zeros((n, n))
    for j in range(n):
        for k in range(j, n):
            Mt[j, k] = Mt[k, j] = length * integral(
                lambda x, j=j, k=k: b.property_at(length * (1 - x), "density_kgpm") * phi(x, j, 0) * phi(x, k, 0)
            )
            Kt[j, k] = Kt[k, j] = length**-3 * integral(
                lambda x, j=j, k=k: (
                    b.property_at(length * (1 - x), "bending_stiffness_v_Nm2") * phi(x, j, 2) * phi(x, k, 2)
                )
            )
    assert np.abs(Me - Mt).max() <= 1e-12 * np.abs(Mt).max()
    assert np.abs(K - Kt).max() <= 1e-12 * np.abs(Kt).max()


def _inertia_line(c: np.ndarray, e: np.ndarray, m0: float, m1: float, m2: float) -> np.ndarray:
    """Inertia about the origin of a straight line of material from ``c`` along unit ``e`` with moments
    m_k = int rho s^k ds (s from c)."""
    one = np.eye(3)
    return (
        m0 * (c @ c * one - np.outer(c, c))
        + m1 * (2 * (c @ e) * one - np.outer(c, e) - np.outer(e, c))
        + m2 * (one - np.outer(e, e))
    )


@pytest.mark.parametrize("case", ["taper", "step"])
def test_mass_properties_against_closed_forms(case):
    """System CM and inertia about it (the kernel's r_c and the rigid-body block M_ww at rest) of a 50 kg hub with
    an offset, skewed boom carrying the distribution, at deployed lengths on both sides of the step and at it,
    against closed forms from the exact material integrals: deployed mass m_d = int_0^L rho, moments about the exit
    int rho s^k ds with s = L - sigma (``BoomSpec.material_moment_kgm``), the stowed rest at the exit. Agreement
    to 1e-12 relative: the split rule is exact for these integrands."""
    hub_J = np.diag([12.0, 15.0, 18.0])
    for length in (2.5, 5.0, 7.5, 10.0):
        sc = _partly_deployed(
            CASES[case],
            length,
            (
                "hub.mass_kg=50.0",
                "hub.inertia_kgm2=[12.0, 15.0, 18.0]",
                "booms.1.attach_m=[0.3, -0.2, 0.1]",
                "booms.1.direction=[0.6, 0.8, 0.0]",
                "booms.1.normal=[0.0, 0.0, 1.0]",
            ),
        )
        model = ReferenceModel(sc, options_of(sc))
        y = initial_state(model)
        y[4:] = 0.0
        M, _, _, _, r_c = model.assemble(0.0, y)
        b = sc.booms[0]
        e = np.array(b.direction)
        attach = np.array(b.attach_m)
        m_d = b.material_mass_kg(0.0, length)
        mu = [b.material_moment_kgm(0.0, length, k) for k in (0, 1, 2)]
        m1 = length * m_d - mu[1]  # int rho s ds with s = L - sigma
        m2 = length**2 * m_d - 2 * length * mu[1] + mu[2]
        m_stow = b.material_mass_kg(0.0, 10.0) - m_d
        M_tot = 50.0 + m_d + m_stow
        assert M_tot == pytest.approx(sc.total_mass_kg, rel=1e-14)
        rc = (m_stow * attach + m_d * attach + m1 * e) / M_tot
        assert r_c == pytest.approx(rc, rel=1e-12, abs=1e-15)
        J = hub_J + 50.0 * (rc @ rc * np.eye(3) - np.outer(rc, rc))
        c = attach - rc
        J += m_stow * (c @ c * np.eye(3) - np.outer(c, c)) + _inertia_line(c, e, m_d, m1, m2)
        assert np.abs(M[:3, :3] - J).max() <= 1e-12 * np.abs(J).max(), (length, M[:3, :3] - J)


# ---------------------------------------------------------------------- uniform limit and breakpoints
def test_uniform_distribution_reproduces_the_uniform_model():
    """A distribution whose stations all carry the boom's uniform values (with an inner step station, so the split
    rule is used) reproduces the uniform model's M, f, f_U, H and r_c in a deflected, deploying, spinning state to
    round-off (1e-12 relative): the two paths integrate the same integrands, one with the fixed rule and the
    precomputed K, the other split, with the basis from its Chebyshev series."""
    flat = [
        "booms.*.distribution.material_coordinate_m=[0.0, 3.0, 7.0, 7.0, 10.0]",
        f"booms.*.distribution.density_kgpm=[{RHO}, {RHO}, {RHO}, {RHO}, {RHO}]",
        f"booms.*.distribution.bending_stiffness_Nm2=[{EI}, {EI}, {EI}, {EI}, {EI}]",
    ]
    base = ["booms.*.length_final_m=10.0", "reference.modes_per_direction=4"]
    uni_sc, dist_sc = scenarios.load("spin_deploy_flexible", base), scenarios.load("spin_deploy_flexible", base + flat)
    uni, dist = ReferenceModel(uni_sc, options_of(uni_sc)), ReferenceModel(dist_sc, options_of(dist_sc))
    y = initial_state(uni)
    y[7:] = 0.02 * np.sin(np.arange(y.size - 7) + 1.0)
    for t in (0.0, 25.0, 40.0):  # L = 5, 7.5, 9 m: stations 3 and 7 inside or not
        for a, b in zip(uni.assemble(t, y), dist.assemble(t, y), strict=True):
            assert np.abs(a - b).max() <= 1e-12 * max(np.abs(a).max(), 1e-30), t


def test_material_steps_cut_the_time_line():
    """The times at which a step of the material reaches the exit (the flux rho(L) U^2 jumps there) are
    integration breakpoints: L(t) = 5 + 0.1 t passes the step at sigma = 8 at t = 30 s; a kink is not a step."""
    sc = scenarios.load(
        "spin_deploy_flexible",
        [
            "booms.1.distribution.material_coordinate_m=[0.0, 3.0, 8.0, 8.0, 35.0]",
            f"booms.1.distribution.density_kgpm=[{RHO}, {RHO}, {RHO}, {3 * RHO}, {2 * RHO}]",
        ],
    )
    assert material_step_times(sc.booms[0]) == pytest.approx([30.0])
    assert material_step_times(sc.booms[1]) == []


# ---------------------------------------------------------------------- deployment: angular momentum
def test_angular_momentum_conserved_through_deployment_with_steps_and_tapers():
    """Gravity off, a spinning four-boom spacecraft (spin_deploy_flexible, 0.1 rad/s) deploying for 60 s: boom 1
    carries a kink at sigma = 3 m and a density step (1x to 3x) at sigma = 8 m that leaves the canister at t = 30 s,
    boom 2 a taper, boom 1 an initial deflection, booms 1 and 2 offset from the hub CM. H is conserved only if the
    stowed mass, the deployed mass and the exit flux rho(L) U^2 are consistent (docs/reference-model.md 10.3: a
    flux with the wrong density is a torque (sigma - r_c) x drho U^2 e_x). Measured relative drift 1.6e-8 at the
    default rtol 1e-8 (the integrator's); with the flux's density replaced by the material's mean (a deliberate
    error, tried once) it is 2.9e-4. The bound 1e-6."""
    sc = scenarios.load(
        "spin_deploy_flexible",
        [
            "orbit.gravity=false",
            "output.duration_s=60",
            "output.step_s=2.0",
            "booms.1.distribution.material_coordinate_m=[0.0, 3.0, 8.0, 8.0, 35.0]",
            f"booms.1.distribution.density_kgpm=[{RHO}, {RHO}, {RHO}, {3 * RHO}, {2 * RHO}]",
            f"booms.1.distribution.bending_stiffness_Nm2=[{EI}, {EI}, {2 * EI}, {3 * EI}, {4 * EI}]",
            f"booms.2.taper.density_tip_kgpm={RHO}",
            f"booms.2.taper.density_root_kgpm={2 * RHO}",
            f"booms.2.taper.bending_stiffness_tip_Nm2={EI}",
            f"booms.2.taper.bending_stiffness_root_Nm2={4 * EI}",
            "booms.1.tip_v_initial_fraction=0.01",
            "booms.1.attach_m=[0.35, 0.1, 0.0]",  # offsets: the exit flux then has a lever arm
            "booms.2.attach_m=[-0.1, 0.35, 0.05]",
        ],
    )
    df = reference_simulate(sc)
    H = df[["H_x_Nms", "H_y_Nms", "H_z_Nms"]].to_numpy()
    drift = np.abs(H - H[0]).max() / np.linalg.norm(H[0])
    assert drift < 1e-6, drift
    assert df["boom1_length_m"].iloc[-1] == pytest.approx(11.0)
    assert df["boom1_tip_v_m"].abs().max() > 1e-2  # the boom vibrates: the test is not of a quiet boom
