"""One boom of the spacecraft (:class:`BoomSpec`): its geometry, material, deployment, initial deflection and tip
body, and the parser of its ``[[booms]]`` table."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from scenarios.distribution import PROPERTIES, MaterialDistribution, read_distribution
from scenarios.schema.names import check_safe_name
from scenarios.schema.profile import DeploymentProfile, check_profile_rates
from scenarios.shapes import tip_fraction_from_mode1
from scenarios.tables import ScenarioError, Table


@dataclass(frozen=True)
class BoomSpec:
    """One boom, clamped to the hub at its attachment point: bending with a stiffness per plane (v and w may
    differ) or ``rigid``; uniform, or with properties varying along its material (``distribution``, a
    ``[booms.distribution]`` or ``[booms.taper]`` table); of fixed length or deploying along ``profile``; with an
    optional initial deflection (first-mode shape) and an optional tip body.

    Boom axes (hub components): ``e_x`` the undeformed boom axis, ``e_z`` the
    normal (out-of-plane deflection w), ``e_y = e_z x e_x`` (in-plane v).
    """

    name: str
    attach_m: tuple[float, float, float]
    direction: tuple[float, float, float]  # unit e_x
    normal: tuple[float, float, float]  # unit e_z, orthogonalised against e_x
    density_kgpm: float
    bending_stiffness_v_Nm2: float  # EI for deflection v (bending in the boom x-y plane)
    bending_stiffness_w_Nm2: float  # EI for deflection w (bending in the boom x-z plane)
    axial_stiffness_N: float
    length_start_m: float
    length_final_m: float
    profile: DeploymentProfile
    tip_v_initial_fraction: float = 0.0  # the tip deflection / L(0) (also when given as mode1_v_initial_fraction)
    tip_w_initial_fraction: float = 0.0
    rigid: bool = False
    #: the first-mode coordinate as given (None: the tip fraction was given); tip fraction = 2 q (scenarios.shapes)
    mode1_v_initial_fraction: float | None = None
    mode1_w_initial_fraction: float | None = None
    #: tip body at the outer end of the material (docs/conventions.md): its mass and its principal moments of
    #: inertia about its own CM in boom axes (x_i, y_i, z_i)
    tip_mass_kg: float = 0.0
    tip_inertia_kgm2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: properties varying along the material (scenarios/distribution.py; docs/conventions.md "Material coordinate");
    #: None: uniform. With a distribution, ``density_kgpm`` and the two bending stiffnesses above hold the
    #: material's length-averages (for estimates); the physics reads :meth:`property_at` and :meth:`material_mass_kg`.
    distribution: MaterialDistribution | None = None

    def property_at(self, material_coordinate_m: Any, prop: str) -> NDArray[np.float64]:
        """Property ``prop`` (``density_kgpm``, ``bending_stiffness_v_Nm2`` or ``bending_stiffness_w_Nm2``) at the
        material coordinate sigma (arc length from the material tip; a point at arc length s from O_i at time t has
        sigma = L_i(t) - s: docs/conventions.md), a number or an array."""
        if self.distribution is not None:
            return self.distribution.at(material_coordinate_m, prop)
        return np.full(np.shape(material_coordinate_m), float(getattr(self, prop)))

    def material_mass_kg(self, from_m: float, to_m: float) -> float:
        """Exact mass of the material between two material coordinates (the deployed part at length L: 0 to L)."""
        if self.distribution is not None:
            return self.distribution.mass_kg(from_m, to_m)
        lo, hi = max(0.0, from_m), min(self.length_final_m, to_m)
        return self.density_kgpm * max(0.0, hi - lo)

    def material_moment_kgm(self, from_m: float, to_m: float, power: int = 1) -> float:
        """Exact ``int rho(sigma) sigma^power d sigma`` between two material coordinates."""
        if self.distribution is not None:
            return self.distribution.integral("density_kgpm", from_m, to_m, power)
        lo, hi = max(0.0, from_m), min(self.length_final_m, to_m)
        q = power + 1
        return self.density_kgpm * max(0.0, hi**q - lo**q) / q

    @property
    def has_tip_body(self) -> bool:
        """True if the boom carries a tip mass or tip inertia."""
        return self.tip_mass_kg > 0.0 or any(j > 0.0 for j in self.tip_inertia_kgm2)

    @cached_property
    def axes_B(self) -> NDArray[np.float64]:
        """Rows e_x, e_y, e_z in hub components (so ``C_iB = axes_B``); computed once per spec, read-only."""
        ex = np.array(self.direction)
        ez = np.array(self.normal)
        axes = np.vstack((ex, np.cross(ez, ex), ez))
        axes.flags.writeable = False
        return axes

    @property
    def total_length_m(self) -> float:
        """Alias of ``length_final_m`` (the whole boom, deployed plus stowed), kept while ``reference_model`` reads
        it."""
        return self.length_final_m

    @property
    def total_mass_kg(self) -> float:
        """Boom material (deployed plus stowed) and the tip body."""
        return self.material_mass_kg(0.0, self.length_final_m) + self.tip_mass_kg

    def length_m_at(self, t_s: Any) -> Any:
        """Alias of ``profile.length_at``, kept while ``exudyn_model`` and ``comparisons.core.motion`` call it."""
        return self.profile.length_at(t_s)

    @classmethod
    def from_table(cls, t: Table) -> BoomSpec:
        name = check_safe_name(t.str("name"), t.key("name"))
        attach = t.vector("attach_m", 3, [0.0, 0.0, 0.0])
        d = np.array(t.vector("direction"))
        if np.linalg.norm(d) < 1e-12:
            raise ScenarioError(f"{t.key('direction')}: zero-length direction")
        ex = d / np.linalg.norm(d)
        n = np.array(t.vector("normal"))
        nz = n - (n @ ex) * ex
        if np.linalg.norm(nz) < 1e-9 * max(1.0, np.linalg.norm(n)):
            raise ScenarioError(f"{t.key('normal')}: zero or parallel to the boom direction")
        ez = nz / np.linalg.norm(nz)
        rho = t.opt_float("density_kgpm")
        EI = t.opt_float("bending_stiffness_Nm2")
        EIv = t.opt_float("bending_stiffness_v_Nm2")
        EIw = t.opt_float("bending_stiffness_w_Nm2")
        EIv = EIv if EIv is not None else EI
        EIw = EIw if EIw is not None else EI
        EA = t.float("axial_stiffness_N", 1.0e6)
        has_table = t.has("deploy_profile_t_s") or t.has("deploy_profile_length_m")
        if has_table:
            for k in ("deploy_rate_mps", "deploy_start_s"):
                if t.has(k):
                    raise ScenarioError(f"{t.key(k)}: give either a rate or a deploy_profile table, not both")
            times = t.float_list("deploy_profile_t_s")
            lengths = t.float_list("deploy_profile_length_m")
            if len(times) != len(lengths):
                raise ScenarioError(
                    f"{t.key('deploy_profile_length_m')}: must have as many entries as deploy_profile_t_s"
                )
            if any(b <= a for a, b in zip(times, times[1:])):
                raise ScenarioError(f"{t.key('deploy_profile_t_s')}: times must increase strictly")
            if times[0] < 0.0:
                raise ScenarioError(f"{t.key('deploy_profile_t_s')}: times must be >= 0")
            if any(b < a for a, b in zip(lengths, lengths[1:])):
                raise ScenarioError(f"{t.key('deploy_profile_length_m')}: lengths must not decrease (no retraction)")
            L0 = t.float("length_start_m", lengths[0])
            Lf = t.float("length_final_m", lengths[-1])
            if not (math.isclose(L0, lengths[0]) and math.isclose(Lf, lengths[-1])):
                raise ScenarioError(
                    f"{t.key('deploy_profile_length_m')}: first/last entries must equal length_start_m/length_final_m"
                )
            profile = DeploymentProfile(times, lengths)
            check_profile_rates(profile, t.key("deploy_profile_t_s"))
        else:
            L0 = t.float("length_start_m")
            Lf = t.float("length_final_m", L0)
            if Lf < L0:
                raise ScenarioError(f"{t.key('length_final_m')}: {Lf} m is below length_start_m = {L0} m")
            rate = t.float("deploy_rate_mps", 0.0)
            t0 = t.float("deploy_start_s", 0.0)
            if Lf > L0 and rate <= 0.0:
                raise ScenarioError(
                    f"{t.key('deploy_rate_mps')}: must be positive when length_final_m > length_start_m"
                )
            if Lf > L0:
                profile = DeploymentProfile((t0, t0 + (Lf - L0) / rate), (L0, Lf))
                check_profile_rates(profile, t.key("deploy_rate_mps"))
            else:
                profile = DeploymentProfile((0.0, 1.0), (L0, L0))
        v0 = t.float("tip_v_initial_fraction", 0.0)
        w0 = t.float("tip_w_initial_fraction", 0.0)
        modes: dict[str, float | None] = {}
        for d, tip in (("v", v0), ("w", w0)):
            q = t.opt_float(f"mode1_{d}_initial_fraction")
            if q is not None and q != 0.0 and tip != 0.0:
                raise ScenarioError(
                    f"{t.key(f'mode1_{d}_initial_fraction')}: give either tip_{d}_initial_fraction or "
                    f"mode1_{d}_initial_fraction, not both"
                )
            modes[d] = q
        # the mode coordinate is held as the tip fraction it implies (scenarios.shapes): every model reads that
        if modes["v"]:
            v0 = tip_fraction_from_mode1(modes["v"])
        if modes["w"]:
            w0 = tip_fraction_from_mode1(modes["w"])
        rigid = t.bool("rigid", False)
        if rigid and (v0 or w0):
            raise ScenarioError(f"{t.key('rigid')}: a rigid boom cannot have an initial tip deflection")
        tip_mass, tip_inertia = _tip_body(t)
        uniform_keys = {"density_kgpm": t.key("density_kgpm")}
        for d in ("v", "w"):
            own = f"bending_stiffness_{d}_Nm2"
            uniform_keys[own] = t.key(own if t.has(own) or EI is None else "bending_stiffness_Nm2")
        uniform = {"density_kgpm": rho, "bending_stiffness_v_Nm2": EIv, "bending_stiffness_w_Nm2": EIw}
        distribution = read_distribution(t, Lf, uniform, uniform_keys)
        if distribution is None:
            if rho is None:
                raise ScenarioError(f"{t.key('density_kgpm')}: required (or a [booms.distribution] / [booms.taper])")
            if EIv is None or EIw is None:
                raise ScenarioError(
                    f"{t.key('bending_stiffness_Nm2')}: required (or both bending_stiffness_v_Nm2 and _w_Nm2)"
                )
        else:  # the uniform fields hold the material's length-averages (estimates only; models read the distribution)
            rho, EIv, EIw = (distribution.mean(p) for p in PROPERTIES)
        t.finish()
        return cls(
            name=name,
            attach_m=attach,
            direction=tuple(ex),  # type: ignore[arg-type]
            normal=tuple(ez),  # type: ignore[arg-type]
            density_kgpm=rho,
            bending_stiffness_v_Nm2=EIv,
            bending_stiffness_w_Nm2=EIw,
            axial_stiffness_N=EA,
            length_start_m=L0,
            length_final_m=Lf,
            profile=profile,
            tip_v_initial_fraction=v0,
            tip_w_initial_fraction=w0,
            rigid=rigid,
            mode1_v_initial_fraction=modes["v"],
            mode1_w_initial_fraction=modes["w"],
            tip_mass_kg=tip_mass,
            tip_inertia_kgm2=tip_inertia,
            distribution=distribution,
        )


def _tip_body(t: Table) -> tuple[float, tuple[float, float, float]]:
    """``tip_mass_kg`` and ``tip_inertia_kgm2`` (three principal moments in boom axes) of a ``[[booms]]`` table.

    The moments of a real body obey the triangle inequality (J_x + J_y >= J_z for every ordering)."""
    mass = t.float("tip_mass_kg", 0.0)
    J = t.vector("tip_inertia_kgm2", 3, [0.0, 0.0, 0.0])
    s = sorted(J)
    if s[0] + s[1] < s[2] * (1.0 - 1e-12):
        raise ScenarioError(f"{t.key('tip_inertia_kgm2')}: principal moments violate the triangle inequality {J}")
    return mass, (float(J[0]), float(J[1]), float(J[2]))
