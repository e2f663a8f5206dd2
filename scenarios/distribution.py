"""Boom properties that vary along the material: ``[booms.distribution]`` tables and the ``[booms.taper]`` shortcut.

The paper lets "the linear density rho_i, stiffness E_i and cross-sectional inertia J_jk,i ... vary along the length
of the boom". Real booms are tapered or carry harness and instruments along them. The properties belong to the
**material** (docs/conventions.md, "Material coordinate"): they are functions of the material coordinate
``sigma`` (m), the arc length of a material point from the **material tip**, the outer end of the boom, which is
the end that leaves the canister first. A material point at arc length ``s`` from the exit O_i at time t has
``sigma = L_i(t) - s``: during deployment the properties move outward with the material that carries them, and
the material still stowed is the root part ``L_i(t) <= sigma <= length_final_m``.

Interpolation (one rule, stated here and in docs/scenarios.md): **piecewise linear** in ``sigma`` between the
stations; a station given twice is a **step** (the first value holds up to it, the second from it on; at the
station itself the value is the root side's, so the function is right-continuous in ``sigma``). Stations run from
``sigma = 0`` (the tip) to ``sigma = length_final_m`` (the material root), non-decreasing.

The integrals here (:meth:`MaterialDistribution.integral`) are exact for piecewise-linear functions: models and
tests use them as the closed form of the boom's mass and its moments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from scenarios.tables import ScenarioError, Table

#: at most this many stations in one distribution (each station is a quadrature breakpoint of a model)
MAX_STATIONS = 1000
#: the properties a distribution carries, in the order of :attr:`MaterialDistribution.values`
PROPERTIES = ("density_kgpm", "bending_stiffness_v_Nm2", "bending_stiffness_w_Nm2")


@dataclass(frozen=True)
class MaterialDistribution:
    """Piecewise-linear properties of a boom's material against the material coordinate (sigma of
    docs/conventions.md, from the tip): ``sigma_m`` holds the stations.

    ``values[p]`` lists property :data:`PROPERTIES` ``[p]`` at the stations; a repeated station is a step.
    """

    sigma_m: tuple[float, ...]
    density_kgpm: tuple[float, ...]
    bending_stiffness_v_Nm2: tuple[float, ...]
    bending_stiffness_w_Nm2: tuple[float, ...]

    # ------------------------------------------------------------------ pieces
    @property
    def values(self) -> tuple[tuple[float, ...], ...]:
        return (self.density_kgpm, self.bending_stiffness_v_Nm2, self.bending_stiffness_w_Nm2)

    @property
    def length_m(self) -> float:
        return self.sigma_m[-1]

    @property
    def breakpoints_m(self) -> tuple[float, ...]:
        """The inner stations (sorted, unique): where a property has a kink or a step."""
        return tuple(sorted({s for s in self.sigma_m[1:-1]}))

    @property
    def steps_m(self) -> tuple[float, ...]:
        """The stations given twice (a property may jump there)."""
        s = self.sigma_m
        return tuple(sorted({s[k] for k in range(len(s) - 1) if s[k + 1] == s[k]}))

    def _pieces(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Starts ``a`` and ends ``b`` of the pieces of positive length, and each property's value at both ends,
        ``f`` of shape (n_properties, n_pieces, 2)."""
        s = np.asarray(self.sigma_m)
        keep = np.flatnonzero(s[1:] > s[:-1])
        v = np.asarray(self.values)  # (P, K)
        f = np.stack((v[:, keep], v[:, keep + 1]), axis=-1)
        return s[keep], s[keep + 1], f

    # ------------------------------------------------------------------ evaluation
    def at(self, material_coordinate_m: ArrayLike, prop: str) -> NDArray[np.float64]:
        """Property ``prop`` (one of :data:`PROPERTIES`) at material coordinates (clipped to the boom)."""
        p = PROPERTIES.index(prop)
        a, b, f = self._pieces()
        x = np.clip(np.asarray(material_coordinate_m, dtype=float), 0.0, self.length_m)
        k = np.clip(np.searchsorted(a, x, side="right") - 1, 0, len(a) - 1)
        t = (x - a[k]) / (b[k] - a[k])
        return f[p, k, 0] + (f[p, k, 1] - f[p, k, 0]) * t

    def integral(self, prop: str, from_m: float, to_m: float, power: int = 0) -> float:
        """Exact ``int prop(sigma) sigma^power d sigma`` from the material coordinate ``from_m`` to ``to_m``
        (``power`` >= 0; the bounds clipped)."""
        p = PROPERTIES.index(prop)
        lo, hi = max(0.0, min(from_m, to_m)), min(self.length_m, max(from_m, to_m))
        sign = 1.0 if to_m >= from_m else -1.0
        a, b, f = self._pieces()
        total = 0.0
        for k in range(len(a)):
            x0, x1 = max(lo, a[k]), min(hi, b[k])
            if x1 <= x0:
                continue
            c1 = (f[p, k, 1] - f[p, k, 0]) / (b[k] - a[k])  # prop = c0 + c1 sigma on this piece
            c0 = f[p, k, 0] - c1 * a[k]
            q = power + 1
            total += c0 * (x1**q - x0**q) / q + c1 * (x1 ** (q + 1) - x0 ** (q + 1)) / (q + 1)
        return sign * total

    def mass_kg(self, from_m: float = 0.0, to_m: float | None = None) -> float:
        """Mass of the material between two material coordinates (default: the whole boom)."""
        return self.integral("density_kgpm", from_m, self.length_m if to_m is None else to_m)

    def mean(self, prop: str) -> float:
        """Length-average of a property over the whole material."""
        return self.integral(prop, 0.0, self.length_m) / self.length_m

    def is_anisotropic(self) -> bool:
        return any(
            not math.isclose(v, w, rel_tol=1e-12, abs_tol=0.0)
            for v, w in zip(self.bending_stiffness_v_Nm2, self.bending_stiffness_w_Nm2, strict=True)
        )


# ---------------------------------------------------------------------- reading the tables
def _uniform(given: dict[str, float | None], prop: str, key: str) -> float:
    value = given[prop]
    if value is None:
        raise ScenarioError(f"{key}: required (the boom-level value, or a list in the distribution)")
    return value


def read_distribution(
    boom: Table, length_final_m: float, uniform: dict[str, float | None], uniform_keys: dict[str, str]
) -> MaterialDistribution | None:
    """The boom's ``[booms.distribution]`` or ``[booms.taper]`` table (None when it has neither).

    ``uniform`` holds the boom-level values of :data:`PROPERTIES` (None where the boom table did not give them);
    a property is given once: either boom-level or in the distribution, never both (``uniform_keys`` name the
    boom-level keys for the error).
    """
    has_dist, has_taper = boom.has("distribution"), boom.has("taper")
    if has_dist and has_taper:
        raise ScenarioError(f"{boom.key('taper')}: give either a distribution or a taper table, not both")
    if not (has_dist or has_taper):
        boom.table("distribution")
        boom.table("taper")
        return None
    if has_dist:
        t = boom.table("distribution")
        sigma = t.float_list("material_coordinate_m")
        if len(sigma) > MAX_STATIONS:
            raise ScenarioError(f"{t.key('material_coordinate_m')}: at most {MAX_STATIONS} stations, got {len(sigma)}")
        if sigma[0] != 0.0:
            raise ScenarioError(f"{t.key('material_coordinate_m')}: must start at 0 (the material tip), got {sigma[0]}")
        if not math.isclose(sigma[-1], length_final_m, rel_tol=1e-12):
            raise ScenarioError(
                f"{t.key('material_coordinate_m')}: must end at length_final_m = {length_final_m} m (the material "
                f"root), got {sigma[-1]}"
            )
        if any(b < a for a, b in zip(sigma, sigma[1:])):
            raise ScenarioError(f"{t.key('material_coordinate_m')}: stations must not decrease")
        if any(a == b == c for a, b, c in zip(sigma, sigma[1:], sigma[2:])):
            raise ScenarioError(f"{t.key('material_coordinate_m')}: a station appears at most twice (a step)")
        if sigma[1] == 0.0 or sigma[-2] == sigma[-1]:
            raise ScenarioError(f"{t.key('material_coordinate_m')}: a step cannot sit at an end of the material")
        lists = {
            "density_kgpm": "density_kgpm",
            "bending_stiffness_v_Nm2": "bending_stiffness_v_Nm2",
            "bending_stiffness_w_Nm2": "bending_stiffness_w_Nm2",
        }
        given: dict[str, tuple[float, ...]] = {}
        if t.has("bending_stiffness_Nm2"):
            for k in ("bending_stiffness_v_Nm2", "bending_stiffness_w_Nm2"):
                if t.has(k):
                    raise ScenarioError(f"{t.key(k)}: give bending_stiffness_Nm2 or the v/w pair, not both")
            both = t.float_list("bending_stiffness_Nm2")
            given["bending_stiffness_v_Nm2"] = given["bending_stiffness_w_Nm2"] = both
            listed_key = {p: t.key("bending_stiffness_Nm2") for p in PROPERTIES[1:]}
        else:
            listed_key = {}
        for prop, name in lists.items():
            if t.has(name):
                given[prop] = t.float_list(name)
                listed_key[prop] = t.key(name)
        for prop, values in given.items():
            if len(values) != len(sigma):
                raise ScenarioError(
                    f"{listed_key[prop]}: must have as many entries as material_coordinate_m ({len(sigma)}), "
                    f"got {len(values)}"
                )
        if not given:
            raise ScenarioError(
                f"{t.key('density_kgpm')}: a distribution lists at least one property "
                "(density_kgpm, bending_stiffness_Nm2 or bending_stiffness_v_Nm2/_w_Nm2)"
            )
        stations = sigma
    else:
        t = boom.table("taper")
        given = {}
        listed_key = {}
        pairs = {
            "density_kgpm": ("density_tip_kgpm", "density_root_kgpm"),
            "bending_stiffness_v_Nm2": ("bending_stiffness_v_tip_Nm2", "bending_stiffness_v_root_Nm2"),
            "bending_stiffness_w_Nm2": ("bending_stiffness_w_tip_Nm2", "bending_stiffness_w_root_Nm2"),
        }
        if t.has("bending_stiffness_tip_Nm2") or t.has("bending_stiffness_root_Nm2"):
            for k in ("bending_stiffness_v_tip_Nm2", "bending_stiffness_v_root_Nm2",
                      "bending_stiffness_w_tip_Nm2", "bending_stiffness_w_root_Nm2"):  # fmt: skip
                if t.has(k):
                    raise ScenarioError(f"{t.key(k)}: give bending_stiffness_tip/root_Nm2 or the v/w pairs, not both")
            pair = (t.float("bending_stiffness_tip_Nm2"), t.float("bending_stiffness_root_Nm2"))
            for prop in PROPERTIES[1:]:
                given[prop] = pair
                listed_key[prop] = t.key("bending_stiffness_tip_Nm2")
        for prop, (tip, root) in pairs.items():
            if t.has(tip) or t.has(root):
                given[prop] = (t.float(tip), t.float(root))
                listed_key[prop] = t.key(tip)
        if not given:
            raise ScenarioError(
                f"{t.key('density_tip_kgpm')}: a taper gives at least one property at both ends "
                "(density_tip/root_kgpm, bending_stiffness_tip/root_Nm2 or the v/w pairs)"
            )
        stations = (0.0, length_final_m)
    t.finish()
    full: dict[str, tuple[float, ...]] = {}
    for prop in PROPERTIES:
        if prop in given:
            if uniform[prop] is not None:
                raise ScenarioError(
                    f"{uniform_keys[prop]}: given both at the boom level and in {listed_key[prop]}; give it once"
                )
            full[prop] = given[prop]
        else:
            full[prop] = (_uniform(uniform, prop, uniform_keys[prop]),) * len(stations)
    return MaterialDistribution(
        sigma_m=tuple(stations),
        density_kgpm=full["density_kgpm"],
        bending_stiffness_v_Nm2=full["bending_stiffness_v_Nm2"],
        bending_stiffness_w_Nm2=full["bending_stiffness_w_Nm2"],
    )
