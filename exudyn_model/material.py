"""Boom properties along the material for the Exudyn model (docs/exudyn-model.md, "Properties along the material").

A boom's density and bending stiffness are functions of the material coordinate sigma (arc length from the material
tip, ``scenarios/distribution.py``). Every node of a boom mesh except the clamped root node is material, so the
material coordinate of node k is the arc length from it to the tip, ``sigma_k = sum(lengths[k:])``, constant in
time for k >= 1; element k holds the material [sigma_{k+1}, sigma_k], the root element [sigma_1, L(t)], which grows
at the exit. Each ObjectANCFCable element has one mass per length and one bending stiffness: it gets

* ``massPerLength`` = (exact mass of its material) / (its length), so the element's mass is exact;
* ``bendingStiffness`` = the length-average of EI over its material;
* the rest of its material's inertia, ``int (rho - massPerLength) S^T S ds``, and bending stiffness,
  ``int (EI - bendingStiffness) S''^T S'' ds``, as a mass and a stiffness matrix on its two nodes (one
  ``ObjectGenericODE2`` per element, :func:`delta_mass_matrix`, :func:`delta_stiffness_matrix`), so that its
  matrices are the consistent ones of the material's properties (without them, the cable's uniform element of the
  right mass has first and second moments off by O(rho' l^3) and the frequencies converge at second order only).

Its momentum, tidal loads and (root element) sliding-material inertia integrate the same density at the element's
quadrature points (:func:`element_quadrature`). The model's density field is then the material's own, advected
with it: a split only re-partitions it, so P and H are kept (tests/exudyn/test_exudyn_distribution.py).

Steps of a property (a station given twice) are made element boundaries (:func:`material_nodes`): the mesh's
material nodes sit at the multiples of the material element length l_e (as for a uniform boom) and at the steps,
a multiple closer than ``STEP_MERGE_FRACTION`` l_e to a step replaced by it. An element then never holds a step, and
its properties are the exact ones for piecewise-constant properties (tests/exudyn/test_exudyn_distribution.py measures
what a step inside an element costs: first-order convergence instead of fourth).

For a uniform boom (``BoomSpec.distribution is None``) every function returns the scenario's values unchanged, so
the uniform model is the one it was, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from exudyn_model.hermite import hermite, hermite_dxi2, plain_hermite
from exudyn_model.quadrature import W_GAUSS, XI_GAUSS, composite_rule
from scenarios.distribution import PROPERTIES, MaterialDistribution
from scenarios.schema import BoomSpec

#: a multiple of l_e closer than this fraction of l_e to a step is dropped (the step is the node): elements stay
#: between 0.3 l_e and 1.3 l_e long
STEP_MERGE_FRACTION = 0.3
_RHO = "density_kgpm"
_EI = "bending_stiffness_v_Nm2"  # the model is isotropic (plan.stiffness refuses EI_v != EI_w)


@dataclass(frozen=True)
class _Pieces:
    """A distribution's pieces as arrays (``MaterialDistribution._pieces``) with, per property, the coefficients
    prop = c0 + c1 sigma on each piece and the cumulative integral at the piece starts: the per-step evaluations
    of the root element (its properties change every step) without the distribution's Python loops."""

    a: NDArray[np.float64]  # (K,) piece starts
    f: NDArray[np.float64]  # (P, K, 2) values at the piece ends
    b: NDArray[np.float64]  # (K,) piece ends
    c0: NDArray[np.float64]  # (P, K)
    c1: NDArray[np.float64]  # (P, K)
    cum: NDArray[np.float64]  # (P, K) int_0^{a_k} prop
    length: float


_PIECES: dict[int, tuple[MaterialDistribution, _Pieces]] = {}


def _pieces(dist: MaterialDistribution) -> _Pieces:
    """The cached :class:`_Pieces` of ``dist`` (by identity: hashing a frozen distribution hashes all its stations,
    every call; the entry holds the distribution, so its id is not reused)."""
    hit = _PIECES.get(id(dist))
    if hit is not None and hit[0] is dist:
        return hit[1]
    if len(_PIECES) > 256:
        _PIECES.clear()
    pieces = _make_pieces(dist)
    _PIECES[id(dist)] = (dist, pieces)
    return pieces


def _make_pieces(dist: MaterialDistribution) -> _Pieces:
    a, b, f = dist._pieces()
    c1 = (f[:, :, 1] - f[:, :, 0]) / (b - a)
    c0 = f[:, :, 0] - c1 * a
    whole = c0 * (b - a) + 0.5 * c1 * (b * b - a * a)
    cum = np.concatenate((np.zeros((f.shape[0], 1)), np.cumsum(whole, axis=1)[:, :-1]), axis=1)
    return _Pieces(a, f, b, c0, c1, cum, dist.length_m)


def _value(dist: MaterialDistribution, sigma: NDArray[np.float64] | float, prop: str) -> NDArray[np.float64]:
    """``dist.at(sigma, prop)`` (the same formula: right-continuous, clipped to the material)."""
    t = _pieces(dist)
    p = PROPERTIES.index(prop)
    x = np.minimum(np.maximum(np.asarray(sigma, dtype=float), 0.0), t.length)  # np.clip: 10x the call overhead
    k = np.minimum(np.maximum(np.searchsorted(t.a, x, side="right") - 1, 0), len(t.a) - 1)
    return t.f[p, k, 0] + (t.f[p, k, 1] - t.f[p, k, 0]) * ((x - t.a[k]) / (t.b[k] - t.a[k]))


def _cumulative(dist: MaterialDistribution, sigma: NDArray[np.float64] | float, prop: str) -> NDArray[np.float64]:
    """int_0^sigma prop (sigma clipped to the material); differences of it equal ``dist.integral`` to round-off."""
    t = _pieces(dist)
    p = PROPERTIES.index(prop)
    x = np.minimum(np.maximum(np.asarray(sigma, dtype=float), 0.0), t.length)
    k = np.minimum(np.maximum(np.searchsorted(t.a, x, side="right") - 1, 0), len(t.a) - 1)
    a = t.a[k]
    return t.cum[p, k] + t.c0[p, k] * (x - a) + 0.5 * t.c1[p, k] * (x * x - a * a)


_EYE3 = np.eye(3)


def _times_eye3(m4: NDArray[np.float64]) -> NDArray[np.float64]:
    """kron(m4, I_3) for a (4, 4) matrix, without np.kron's overhead (it runs every step for the root)."""
    return (m4[:, None, :, None] * _EYE3[None, :, None, :]).reshape(12, 12)


def node_sigma(lengths: list[float] | NDArray[np.float64]) -> NDArray[np.float64]:
    """Material coordinate of every node (root first): the arc length from the node to the tip."""
    ls = np.asarray(lengths, dtype=float)
    return np.concatenate((np.cumsum(ls[::-1])[::-1], [0.0]))


def element_mass_per_length(spec: BoomSpec, lengths: list[float] | NDArray[np.float64]) -> NDArray[np.float64]:
    """Mass per length of every element (root first): the exact mass of its material over its length."""
    n = len(lengths)
    if spec.distribution is None:
        return np.full(n, spec.density_kgpm)
    sg = node_sigma(lengths)
    return np.array([spec.material_mass_kg(sg[k + 1], sg[k]) / float(lengths[k]) for k in range(n)])


def element_bending_stiffness(
    spec: BoomSpec, lengths: list[float] | NDArray[np.float64], uniform_Nm2: float
) -> NDArray[np.float64]:
    """Bending stiffness of every element (root first): the length-average of EI over its material
    (``uniform_Nm2`` for a uniform boom)."""
    n = len(lengths)
    dist = spec.distribution
    if dist is None:
        return np.full(n, uniform_Nm2)
    sg = node_sigma(lengths)
    return np.array([dist.integral(_EI, sg[k + 1], sg[k]) / float(lengths[k]) for k in range(n)])


def root_properties(spec: BoomSpec, material_length_m: float, root_length_m: float) -> tuple[float, float]:
    """(mass per length, bending stiffness) of the root element [sigma_1, sigma_1 + l] of a boom with a
    distribution (``material_length_m`` = sigma_1, the material coordinate of node 1)."""
    dist = spec.distribution
    assert dist is not None
    s = np.array([material_length_m, material_length_m + root_length_m])
    m = _cumulative(dist, s, _RHO)
    ei = _cumulative(dist, s, _EI)
    return float(m[1] - m[0]) / root_length_m, float(ei[1] - ei[0]) / root_length_m


def exit_density(spec: BoomSpec, length_m: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """Density of the material at the exit O_i when the deployed length is L: rho(sigma = L), the value on the stowed
    side at a step (right-continuous), the material that emerges next."""
    if spec.distribution is None:
        return np.asarray(spec.property_at(length_m, _RHO), dtype=float)
    return _value(spec.distribution, length_m, _RHO)


def stowed_mass(spec: BoomSpec, length_m: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """Mass of the stowed material L <= sigma <= L_final (a point mass at O_i in the model)."""
    L = np.asarray(length_m, dtype=float)
    if spec.distribution is None:
        return spec.density_kgpm * (spec.length_final_m - L)
    return _cumulative(spec.distribution, spec.length_final_m, _RHO) - _cumulative(spec.distribution, L, _RHO)


def rod_moments(spec: BoomSpec, length_m: float) -> tuple[float, float, float]:
    """int rho s^k ds, k = 0, 1, 2, over the deployed material of length L, s the arc length from O_i
    (s = L - sigma): the moments of a rigid boom's rod."""
    L = float(length_m)
    if spec.distribution is None:
        rho = spec.density_kgpm
        return rho * L, rho * L**2 / 2, rho * L**3 / 3
    M0 = spec.material_moment_kgm(0.0, L, 0)
    M1 = spec.material_moment_kgm(0.0, L, 1)
    M2 = spec.material_moment_kgm(0.0, L, 2)
    return M0, L * M0 - M1, L * L * M0 - 2.0 * L * M1 + M2


def period_properties(spec: BoomSpec, bending_stiffness_Nm2: float) -> tuple[float, float]:
    """(EI, rho) for the first-bending-period estimates of the step rule: conservative (the shortest period),
    the largest EI and the smallest density over the material; the uniform values for a uniform boom."""
    dist = spec.distribution
    if dist is None:
        return bending_stiffness_Nm2, spec.density_kgpm
    EI = max(max(dist.bending_stiffness_v_Nm2), max(dist.bending_stiffness_w_Nm2))
    return EI, min(dist.density_kgpm)


def material_nodes(spec: BoomSpec, element_length_m: float) -> NDArray[np.float64] | None:
    """Material coordinates of the mesh's material nodes for a boom whose properties have steps (None without
    steps: the plain multiples of l_e, ``mesh.initial_layout`` and ``BoomMesh.split_root``): the multiples of l_e
    from the tip, and the steps, a multiple within STEP_MERGE_FRACTION l_e of a step replaced by the step."""
    dist = spec.distribution
    if dist is None or not dist.steps_m:
        return None
    le = element_length_m
    n = int(round(spec.length_final_m / le))
    steps = np.asarray(dist.steps_m, dtype=float)
    grid = [k * le for k in range(n + 1) if k in (0, n) or np.abs(steps - k * le).min() >= STEP_MERGE_FRACTION * le]
    return np.array(sorted(set(grid) | set(steps.tolist())))


def next_material_node(spec: BoomSpec, element_length_m: float, sigma_m: float) -> float:
    """Length of the next material element a boom's root element gives off when its outermost material node is
    at ``sigma_m``: l_e, or up to the next node of :func:`material_nodes`."""
    nodes = material_nodes(spec, element_length_m)
    if nodes is None:
        return element_length_m
    above = nodes[nodes > sigma_m + 1e-9 * element_length_m]
    return float(above[0] - sigma_m) if above.size else element_length_m


def element_quadrature(
    spec: BoomSpec, sigma_out_m: float, length_m: float, composite: bool = False
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Quadrature of an element holding the material [sigma_out, sigma_out + l] (xi = 1 at sigma_out, the outer
    node; xi = 0 at the inner one): points ``xi``, unit weights ``w`` (sum 1) and masses ``m = rho(sigma(xi)) l w``.

    Plain: the 5-point Gauss rule (exact for a linear density times a polynomial of degree <= 8; material elements
    never hold a step, ``material_nodes``). ``composite`` (the root element, whose material changes as it grows):
    two 5-point rules split at the step inside it (the first, if it holds several), else at the first kink inside
    it, else at xi = 1/2, so that a single step or kink in the root element is integrated exactly.
    """
    l = float(length_m)
    dist = spec.distribution
    if not composite:
        xi, w = XI_GAUSS.copy(), W_GAUSS.copy()
    else:
        cut = 0.5
        if dist is not None:
            inside = [x for x in dist.steps_m if sigma_out_m < x < sigma_out_m + l] or [
                x for x in dist.breakpoints_m if sigma_out_m < x < sigma_out_m + l
            ]
            if inside:
                cut = 1.0 - (inside[0] - sigma_out_m) / l
        xi, w = composite_rule(cut)
    sigma = sigma_out_m + (1.0 - xi) * l
    rho = np.asarray(spec.property_at(sigma, _RHO), dtype=float) if dist is None else _value(dist, sigma, _RHO)
    return xi, w, rho * l * w


def delta_mass_matrix(
    xi: NDArray[np.float64], w: NDArray[np.float64], m: NDArray[np.float64], mass_per_length: float, length_m: float
) -> NDArray[np.float64]:
    """Mass matrix (12, 12) on an element's node coordinates [r0, r0', r1, r1'] that adds to the cable's uniform
    ``mass_per_length`` the rest of the material's inertia: sum_g (m_g - mass_per_length l w_g) S_g^T S_g with
    S = [S1, l S2, S3, l S4] (x) I_3 (the cable's Hermite interpolation)."""
    l = float(length_m)
    s = hermite(xi, l)
    c = m - mass_per_length * l * w
    return _times_eye3((s * c[:, None]).T @ s)


def delta_stiffness_matrix(
    spec: BoomSpec,
    sigma_out_m: float,
    length_m: float,
    xi: NDArray[np.float64],
    w: NDArray[np.float64],
    bending_stiffness_Nm2: float,
) -> NDArray[np.float64]:
    """Stiffness matrix (12, 12) on an element's node coordinates [r0, r0', r1, r1'] that adds to the cable's uniform
    ``bending_stiffness_Nm2`` (the material's mean) the rest of the material's bending stiffness: the energy
    1/2 int (EI - EI_mean) |r''|^2 ds = 1/2 q^T dK q, dK = sum_g (EI_g - EI_mean) l w_g B_g^T B_g, B = S'' (x) I_3.

    |r''| is the curvature of a unit-slope line (the cable's axial strain, ~1e-7, is neglected in this part only);
    the energy is invariant under translations and rotations of q, so its forces are internal (no net force or
    moment). Exact for the piecewise-linear EI with the element's quadrature (``element_quadrature``)."""
    l = float(length_m)
    B = hermite_dxi2(xi, l) / l**2
    sigma = sigma_out_m + (1.0 - xi) * l
    dist = spec.distribution
    EI = np.asarray(spec.property_at(sigma, _EI), dtype=float) if dist is None else _value(dist, sigma, _EI)
    c = (EI - bending_stiffness_Nm2) * l * w
    return _times_eye3((B * c[:, None]).T @ B)


@lru_cache(maxsize=256)
def _composite_rule(cut: float) -> tuple[NDArray[np.float64], ...]:
    """The root element's composite rule with the plain Hermite polynomials at its points (cached by the cut: the
    root element's material changes every step, its cut rarely)."""
    xi, w = composite_rule(cut)
    return (xi, w, *plain_hermite(xi))


@dataclass(frozen=True)
class RootUpdate:
    """Everything a boom's root element [sigma_1, sigma_1 + l] needs each step (its material changes as it grows):
    the cable's mass per length and EI (the means), the composite rule's points, plain Hermite values and material
    masses, and the correction matrices of the ObjectGenericODE2."""

    mass_per_length: float
    bending_stiffness: float
    xi: NDArray[np.float64]
    masses: NDArray[np.float64]
    N: NDArray[np.float64]
    dN: NDArray[np.float64]
    ddN: NDArray[np.float64]
    dM: NDArray[np.float64]
    dK: NDArray[np.float64]


def root_update(spec: BoomSpec, material_length_m: float, root_length_m: float) -> RootUpdate:
    """:class:`RootUpdate` of a boom with a distribution (the same quantities as :func:`root_properties`,
    :func:`element_quadrature` with ``composite``, :func:`delta_mass_matrix` and :func:`delta_stiffness_matrix`,
    in one pass)."""
    dist = spec.distribution
    assert dist is not None
    s1, l = float(material_length_m), float(root_length_m)
    mpl, EI_mean = root_properties(spec, s1, l)
    cut = 0.5
    inside = [x for x in dist.steps_m if s1 < x < s1 + l] or [x for x in dist.breakpoints_m if s1 < x < s1 + l]
    if inside:
        cut = 1.0 - (inside[0] - s1) / l
    xi, w, N, dN, ddN = _composite_rule(cut)
    sigma = s1 + (1.0 - xi) * l
    m = _value(dist, sigma, _RHO) * l * w
    EI = _value(dist, sigma, _EI)
    scale = np.array([1.0, l, 1.0, l])
    S = N * scale
    B = ddN * scale / l**2
    dM = _times_eye3((S * (m - mpl * l * w)[:, None]).T @ S)
    dK = _times_eye3((B * ((EI - EI_mean) * l * w)[:, None]).T @ B)
    return RootUpdate(mpl, EI_mean, xi, m, N, dN, ddN, dM, dK)
