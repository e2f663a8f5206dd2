"""Scenario schema: frozen, validated dataclasses built from a TOML table.

Every key carries its unit in its name (``_m``, ``_kg``, ``_s``, ``_deg``,
``_radps``, ...); angles given in degrees in the file are stored in radians.
Validation errors name the offending key as a dotted path (``booms[2].direction``).
The key reference is ``docs/scenarios.md``.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from scenarios.criteria import CriteriaSpec, parse_criteria
from scenarios.orbit import KeplerOrbit


class ScenarioError(ValueError):
    """A scenario file or override is invalid; the message names the key."""


# --------------------------------------------------------------------------- helpers
class _Table:
    """Reads keys from one TOML table, checking types, and rejects leftovers."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, Mapping):
            raise ScenarioError(f"{path}: expected a table, got {type(data).__name__}")
        self.data = dict(data)
        self.path = path
        self.used: set[str] = set()
        self.known: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def has(self, name: str) -> bool:
        self.known.add(name)
        return name in self.data

    def _get(self, name: str, default: Any) -> Any:
        self.used.add(name)
        if name not in self.data:
            if default is _REQUIRED:
                raise ScenarioError(f"{self.key(name)}: required key is missing")
            return default
        return self.data[name]

    def float(self, name: str, default: Any = None, *, min: float | None = None, positive: bool = False) -> float:
        if default is None:
            default = _REQUIRED
        value = self._get(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{self.key(name)}: expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ScenarioError(f"{self.key(name)}: must be finite, got {value}")
        if positive and value <= 0.0:
            raise ScenarioError(f"{self.key(name)}: must be positive, got {value}")
        if min is not None and value < min:
            raise ScenarioError(f"{self.key(name)}: must be >= {min}, got {value}")
        return value

    def opt_float(self, name: str, **kw: Any) -> float | None:
        return self.float(name, **kw) if self.has(name) else (self.used.add(name) or None)

    def int(self, name: str, default: Any = None, *, min: int | None = None) -> int:
        value = self._get(name, _REQUIRED if default is None else default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{self.key(name)}: expected an integer, got {value!r}")
        if min is not None and value < min:
            raise ScenarioError(f"{self.key(name)}: must be >= {min}, got {value}")
        return value

    def bool(self, name: str, default: Any = None) -> bool:
        value = self._get(name, _REQUIRED if default is None else default)
        if not isinstance(value, bool):
            raise ScenarioError(f"{self.key(name)}: expected true or false, got {value!r}")
        return value

    def str(self, name: str, default: Any = None, *, choices: tuple[str, ...] | None = None) -> str:
        value = self._get(name, _REQUIRED if default is None else default)
        if not isinstance(value, str):
            raise ScenarioError(f"{self.key(name)}: expected a string, got {value!r}")
        if choices is not None and value not in choices:
            raise ScenarioError(f"{self.key(name)}: must be one of {list(choices)}, got {value!r}")
        return value

    def vector(self, name: str, n: int = 3, default: Any = None) -> tuple[float, ...]:
        value = self._get(name, _REQUIRED if default is None else default)
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise ScenarioError(f"{self.key(name)}: expected a list of {n} numbers, got {value!r}")
        out = []
        for item in value:
            if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
                raise ScenarioError(f"{self.key(name)}: expected finite numbers, got {value!r}")
            out.append(float(item))
        return tuple(out)

    def float_list(self, name: str) -> tuple[float, ...]:
        value = self._get(name, _REQUIRED)
        if not isinstance(value, (list, tuple)) or len(value) < 2:
            raise ScenarioError(f"{self.key(name)}: expected a list of at least two numbers")
        for item in value:
            if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
                raise ScenarioError(f"{self.key(name)}: expected finite numbers, got {item!r}")
        return tuple(float(v) for v in value)

    def table(self, name: str, required: bool = False) -> _Table:
        self.used.add(name)
        if name not in self.data:
            if required:
                raise ScenarioError(f"{self.key(name)}: required table is missing")
            return _Table({}, self.key(name))
        return _Table(self.data[name], self.key(name))

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise ScenarioError(f"{self.key(unknown[0])}: unknown key (known: {sorted(self.used | self.known)})")


_REQUIRED = object()


# --------------------------------------------------------------------------- sections
@dataclass(frozen=True)
class OrbitSpec:
    """Keplerian orbit of the system centre of mass."""

    mu_m3ps2: float = 3.986004418e14
    earth_radius_m: float = 6378137.0
    perigee_altitude_m: float = 6.0e6
    eccentricity: float = 0.0
    true_anomaly0_rad: float = 0.0
    gravity: bool = True  # false: no gravitational forces; the orbital frame still rotates

    @property
    def kepler(self) -> KeplerOrbit:
        return KeplerOrbit(
            self.mu_m3ps2, self.earth_radius_m + self.perigee_altitude_m, self.eccentricity, self.true_anomaly0_rad
        )

    @classmethod
    def from_table(cls, t: _Table) -> OrbitSpec:
        spec = cls(
            mu_m3ps2=t.float("mu_m3ps2", cls.mu_m3ps2, positive=True),
            earth_radius_m=t.float("earth_radius_m", cls.earth_radius_m, positive=True),
            perigee_altitude_m=t.float("perigee_altitude_m", cls.perigee_altitude_m, min=0.0),
            eccentricity=t.float("eccentricity", cls.eccentricity, min=0.0),
            true_anomaly0_rad=math.radians(t.float("true_anomaly0_deg", 0.0)),
            gravity=t.bool("gravity", True),
        )
        if spec.eccentricity >= 1.0:
            raise ScenarioError(f"{t.key('eccentricity')}: must be below 1 (closed orbit), got {spec.eccentricity}")
        t.finish()
        return spec


@dataclass(frozen=True)
class HubSpec:
    """Central rigid body; inertia about its own CM O_0 in hub axes."""

    mass_kg: float
    inertia_kgm2: tuple[tuple[float, float, float], ...]
    box_size_m: tuple[float, float, float] = (1.0, 1.0, 1.0)  # drawing only

    @property
    def inertia(self) -> NDArray[np.float64]:
        return np.array(self.inertia_kgm2, dtype=float)

    @classmethod
    def from_table(cls, t: _Table) -> HubSpec:
        mass = t.float("mass_kg", positive=True)
        raw = t._get("inertia_kgm2", _REQUIRED)
        key = t.key("inertia_kgm2")
        if isinstance(raw, (list, tuple)) and len(raw) == 3 and all(isinstance(x, (int, float)) for x in raw):
            raw = [[raw[0], 0, 0], [0, raw[1], 0], [0, 0, raw[2]]]
        try:
            J = np.array(raw, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"{key}: expected a 3x3 matrix or 3 principal values") from exc
        if J.shape != (3, 3) or not np.all(np.isfinite(J)):
            raise ScenarioError(f"{key}: expected a 3x3 matrix or 3 principal values, got shape {J.shape}")
        if not np.allclose(J, J.T, rtol=1e-12, atol=1e-12 * np.abs(J).max()):
            raise ScenarioError(f"{key}: inertia matrix must be symmetric")
        eig = np.linalg.eigvalsh(J)
        if eig[0] <= 0.0:
            raise ScenarioError(f"{key}: inertia matrix must be positive definite (eigenvalues {eig})")
        if eig[0] + eig[1] < eig[2] * (1.0 - 1e-12):
            raise ScenarioError(f"{key}: principal moments violate the triangle inequality {eig}")
        box = t.vector("box_size_m", 3, [1.0, 1.0, 1.0])
        if min(box) <= 0.0:
            raise ScenarioError(f"{t.key('box_size_m')}: sizes must be positive")
        t.finish()
        return cls(mass, tuple(tuple(float(x) for x in row) for row in J), box)  # type: ignore[arg-type]


@dataclass(frozen=True)
class DeploymentProfile:
    """Prescribed deployed length L(t): piecewise linear through (t_s, length_m), held outside."""

    t_s: tuple[float, ...]
    length_m: tuple[float, ...]

    def length_at(self, t_s: Any) -> Any:
        return np.interp(t_s, self.t_s, self.length_m)

    def rate_at(self, t_s: float) -> float:
        """dL/dt on the segment containing t (right-continuous at breakpoints)."""
        t, L = self.t_s, self.length_m
        if t_s < t[0] or t_s >= t[-1]:
            return 0.0
        k = int(np.searchsorted(t, t_s, side="right")) - 1
        return (L[k + 1] - L[k]) / (t[k + 1] - t[k])

    @property
    def breakpoints_s(self) -> tuple[float, ...]:
        """Times where dL/dt jumps (segment ends whose neighbouring rates differ)."""
        t, L = self.t_s, self.length_m
        rates = [0.0] + [(L[k + 1] - L[k]) / (t[k + 1] - t[k]) for k in range(len(t) - 1)] + [0.0]
        return tuple(t[k] for k in range(len(t)) if not math.isclose(rates[k], rates[k + 1], abs_tol=1e-15))

    @property
    def is_fixed(self) -> bool:
        return self.length_m[0] == self.length_m[-1]


@dataclass(frozen=True)
class BoomSpec:
    """One cantilevered, deploying, uniform Euler-Bernoulli boom.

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
    tip_v_initial_fraction: float = 0.0
    tip_w_initial_fraction: float = 0.0
    rigid: bool = False

    @property
    def axes_B(self) -> NDArray[np.float64]:
        """Rows e_x, e_y, e_z in hub components (so ``C_iB = axes_B``)."""
        ex = np.array(self.direction)
        ez = np.array(self.normal)
        return np.vstack((ex, np.cross(ez, ex), ez))

    @property
    def total_length_m(self) -> float:
        """Length of the whole boom (deployed plus stowed)."""
        return self.length_final_m

    @property
    def total_mass_kg(self) -> float:
        return self.density_kgpm * self.total_length_m

    def length_m_at(self, t_s: Any) -> Any:
        return self.profile.length_at(t_s)

    @classmethod
    def from_table(cls, t: _Table) -> BoomSpec:
        name = t.str("name")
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
        rho = t.float("density_kgpm", positive=True)
        EI = t.opt_float("bending_stiffness_Nm2", positive=True)
        EIv = t.opt_float("bending_stiffness_v_Nm2", positive=True)
        EIw = t.opt_float("bending_stiffness_w_Nm2", positive=True)
        EIv = EIv if EIv is not None else EI
        EIw = EIw if EIw is not None else EI
        if EIv is None or EIw is None:
            raise ScenarioError(
                f"{t.key('bending_stiffness_Nm2')}: required (or both bending_stiffness_v_Nm2 and _w_Nm2)"
            )
        EA = t.float("axial_stiffness_N", 1.0e6, positive=True)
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
            L0 = t.float("length_start_m", lengths[0], positive=True)
            Lf = t.float("length_final_m", lengths[-1], positive=True)
            if not (math.isclose(L0, lengths[0]) and math.isclose(Lf, lengths[-1])):
                raise ScenarioError(
                    f"{t.key('deploy_profile_length_m')}: first/last entries must equal length_start_m/length_final_m"
                )
            profile = DeploymentProfile(times, lengths)
        else:
            L0 = t.float("length_start_m", positive=True)
            Lf = t.float("length_final_m", L0, positive=True)
            if Lf < L0:
                raise ScenarioError(f"{t.key('length_final_m')}: {Lf} m is below length_start_m = {L0} m")
            rate = t.float("deploy_rate_mps", 0.0, min=0.0)
            t0 = t.float("deploy_start_s", 0.0, min=0.0)
            if Lf > L0 and rate <= 0.0:
                raise ScenarioError(
                    f"{t.key('deploy_rate_mps')}: must be positive when length_final_m > length_start_m"
                )
            if Lf > L0:
                profile = DeploymentProfile((t0, t0 + (Lf - L0) / rate), (L0, Lf))
            else:
                profile = DeploymentProfile((0.0, 1.0), (L0, L0))
        v0 = t.float("tip_v_initial_fraction", 0.0)
        w0 = t.float("tip_w_initial_fraction", 0.0)
        for key, value in (("tip_v_initial_fraction", v0), ("tip_w_initial_fraction", w0)):
            if abs(value) > 0.3:
                raise ScenarioError(f"{t.key(key)}: {value} is beyond the small-deflection range (|value| <= 0.3)")
        rigid = t.bool("rigid", False)
        if rigid and (v0 or w0):
            raise ScenarioError(f"{t.key('rigid')}: a rigid boom cannot have an initial tip deflection")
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
        )


_ANGLES = ("roll", "yaw", "pitch")
#: top-level tables that configure models or comparisons, not the physical problem
MODEL_TABLES = ("reference", "exudyn", "criteria", "title", "assumptions", "tags")


@dataclass(frozen=True)
class InitialSpec:
    """Hub attitude relative to the orbital frame at t = 0 and its rates (relative to the orbital frame)."""

    roll_rad: float = 0.0
    yaw_rad: float = 0.0
    pitch_rad: float = 0.0
    roll_rate_radps: float = 0.0
    yaw_rate_radps: float = 0.0
    pitch_rate_radps: float = 0.0

    @classmethod
    def from_table(cls, t: _Table, thetadot0_radps: float) -> InitialSpec:
        values: dict[str, float] = {}
        for angle in _ANGLES:
            values[f"{angle}_rad"] = math.radians(t.float(f"{angle}_deg", 0.0))
            k_theta, k_rad = f"{angle}_rate_thetadot", f"{angle}_rate_radps"
            if t.has(k_theta) and t.has(k_rad):
                raise ScenarioError(f"{t.key(k_rad)}: give either {k_theta} or {k_rad}, not both")
            if t.has(k_theta):
                values[k_rad] = t.float(k_theta) * thetadot0_radps
            else:
                values[k_rad] = t.float(k_rad, 0.0)
            t.used.update({k_theta, k_rad})
        if abs(values["yaw_rad"]) >= math.pi / 2 - 1e-6:
            raise ScenarioError(f"{t.key('yaw_deg')}: must be inside (-90, 90) degrees (angle singularity)")
        t.finish()
        return cls(**values)


@dataclass(frozen=True)
class OutputSpec:
    """Common output grid ``t = 0, step, 2 step, ...`` up to the duration, which both models are asked for."""

    duration_s: float
    step_s: float

    def times_s(self) -> NDArray[np.float64]:
        n = int(math.floor(self.duration_s / self.step_s + 1e-9))
        return self.step_s * np.arange(n + 1, dtype=float)

    @classmethod
    def from_table(cls, t: _Table, period_s: float) -> OutputSpec:
        if t.has("duration_orbits") and t.has("duration_s"):
            raise ScenarioError(f"{t.key('duration_s')}: give either duration_orbits or duration_s, not both")
        if t.has("duration_s"):
            duration = t.float("duration_s", positive=True)
            t.used.add("duration_orbits")
        else:
            duration = t.float("duration_orbits", 1.0, positive=True) * period_s
            t.used.add("duration_s")
        step = t.float("step_s", 10.0, positive=True)
        if step > duration:
            raise ScenarioError(f"{t.key('step_s')}: {step} s exceeds the duration {duration} s")
        if duration / step > 2e6:
            raise ScenarioError(f"{t.key('step_s')}: more than 2e6 output samples requested")
        t.finish()
        return cls(duration, step)


@dataclass(frozen=True)
class ReferenceOptions:
    """Options of the assumed-mode reference model (defaults as in the paper)."""

    modes_per_direction: int = 2
    foreshortening: bool = True  # axial foreshortening -> centrifugal and gravity-gradient stiffening
    cm_shift: bool = True  # system CM moves with deployment and deflection
    offsets: bool = True  # attachment offsets sigma_i (false: booms attached at the hub CM)
    rtol: float = 1e-8
    atol_attitude: float = 1e-10  # quaternion components (~ rad)
    atol_rate_radps: float = 1e-13  # hub angular velocity
    atol_deflection_m: float = 1e-7  # modal amplitudes
    atol_deflection_rate_mps: float = 1e-7  # modal rates
    method: str = "LSODA"
    quadrature_points: int = 16  # Gauss points per boom for the modal integrals
    shape_functions: str = "eigen"  # "eigen": cantilever eigenfunctions; "polynomial": xi^2, xi^3, ...

    @classmethod
    def from_table(cls, t: _Table) -> ReferenceOptions:
        opts = cls(
            modes_per_direction=t.int("modes_per_direction", 2, min=1),
            foreshortening=t.bool("foreshortening", True),
            cm_shift=t.bool("cm_shift", True),
            offsets=t.bool("offsets", True),
            rtol=t.float("rtol", 1e-8, positive=True),
            atol_attitude=t.float("atol_attitude", 1e-10, positive=True),
            atol_rate_radps=t.float("atol_rate_radps", 1e-13, positive=True),
            atol_deflection_m=t.float("atol_deflection_m", 1e-7, positive=True),
            atol_deflection_rate_mps=t.float("atol_deflection_rate_mps", 1e-7, positive=True),
            method=t.str("method", "LSODA", choices=("LSODA", "Radau", "BDF", "DOP853", "RK45")),
            quadrature_points=t.int("quadrature_points", 16, min=4),
            shape_functions=t.str("shape_functions", "eigen", choices=("eigen", "polynomial")),
        )
        if opts.modes_per_direction > 8:
            raise ScenarioError(f"{t.key('modes_per_direction')}: at most 8 modes are supported")
        t.finish()
        return opts


@dataclass(frozen=True)
class ExudynOptions:
    """Options of the Exudyn ANCF model (see ``docs/exudyn-model.md``)."""

    elements_per_boom: int = 8  # elements of a fully deployed boom (converged: docs/exudyn-model.md)
    step_s: float = 4.0  # largest time step (the solver uses output_step / m <= this)
    min_step_s: float = 0.01  # lower bound of the deployment-phase step rule
    steps_per_bending_period: float = 80.0  # deployment-phase rule: h <= T1(L) / this
    steps_per_revolution: float = 250.0  # spin rule: h <= 2 pi / (this |omega_BN(0)|)
    spectral_radius: float = 0.6  # generalized-alpha numerical damping (rho_inf)
    axial_stiffness_N: float | None = 1.0e5  # EA used for every flexible boom (None: the boom's own EA)
    newton_relative_tolerance: float = 1e-10
    newton_absolute_tolerance: float = 1e-7
    linear_solver: str = "EigenSparse"  # Exudyn LinearSolverType: EigenSparse or EXUdense
    lobatto_axial_integration: bool = True  # ANCF useReducedOrderIntegration = 2 (else 0, full Gauss)

    @classmethod
    def from_table(cls, t: _Table) -> ExudynOptions:
        ea = t.opt_float("axial_stiffness_N", positive=True) if t.has("axial_stiffness_N") else 1.0e5
        if t.has("boom_axial_stiffness") and t.bool("boom_axial_stiffness"):
            ea = None
        t.used.add("boom_axial_stiffness")
        opts = cls(
            elements_per_boom=t.int("elements_per_boom", 8, min=1),
            step_s=t.float("step_s", 4.0, positive=True),
            min_step_s=t.float("min_step_s", 0.01, positive=True),
            steps_per_bending_period=t.float("steps_per_bending_period", 80.0, positive=True),
            steps_per_revolution=t.float("steps_per_revolution", 250.0, positive=True),
            spectral_radius=t.float("spectral_radius", 0.6, min=0.0),
            axial_stiffness_N=ea,
            newton_relative_tolerance=t.float("newton_relative_tolerance", 1e-10, positive=True),
            newton_absolute_tolerance=t.float("newton_absolute_tolerance", 1e-7, positive=True),
            linear_solver=t.str("linear_solver", "EigenSparse", choices=("EigenSparse", "EXUdense")),
            lobatto_axial_integration=t.bool("lobatto_axial_integration", True),
        )
        if opts.spectral_radius > 1.0:
            raise ScenarioError(f"{t.key('spectral_radius')}: must be in [0, 1], got {opts.spectral_radius}")
        if opts.min_step_s > opts.step_s:
            raise ScenarioError(f"{t.key('min_step_s')}: {opts.min_step_s} s exceeds step_s = {opts.step_s} s")
        t.finish()
        return opts


@dataclass(frozen=True)
class Scenario:
    """A complete problem statement: spacecraft, orbit, initial state, output grid and model options."""

    name: str
    title: str
    source: str
    assumptions: str
    orbit: OrbitSpec
    hub: HubSpec
    booms: tuple[BoomSpec, ...]
    initial: InitialSpec
    output: OutputSpec
    reference: ReferenceOptions
    exudyn: ExudynOptions
    criteria: CriteriaSpec = field(default_factory=CriteriaSpec)
    tags: tuple[str, ...] = ()
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def total_mass_kg(self) -> float:
        return self.hub.mass_kg + sum(b.total_mass_kg for b in self.booms)

    @property
    def content_hash(self) -> str:
        """sha256 of the validated raw table (overrides applied): the scenario's identity for caching."""
        blob = json.dumps(self.raw, sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    @property
    def problem_hash(self) -> str:
        """sha256 of the physical problem only (model option tables and criteria left out): two runs of
        different model settings describe the same problem when these agree."""
        physical = {k: v for k, v in self.raw.items() if k not in MODEL_TABLES}
        blob = json.dumps(physical, sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    def model_input_hash(self, model_table: str) -> str:
        """sha256 of what one model's result depends on: the physical problem and that model's own options
        table (``"reference"`` or ``"exudyn"``); criteria and texts are left out."""
        physical = {k: v for k, v in self.raw.items() if k not in MODEL_TABLES}
        physical[model_table] = self.raw.get(model_table, {})
        blob = json.dumps(physical, sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    def times_s(self) -> NDArray[np.float64]:
        return self.output.times_s()

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        top = _Table(data, "")
        name = top.str("name")
        if not name or any(c.isspace() for c in name):
            raise ScenarioError(f"name: must be a non-empty identifier without spaces, got {name!r}")
        title = top.str("title", name)
        source = top.str("source")
        if not source.strip():
            raise ScenarioError("source: must name the paper figure or reference the scenario reproduces")
        assumptions = top.str("assumptions", "")
        raw_tags = top._get("tags", [])
        if not isinstance(raw_tags, list) or not all(isinstance(x, str) for x in raw_tags):
            raise ScenarioError("tags: expected a list of strings")
        orbit = OrbitSpec.from_table(top.table("orbit"))
        hub = HubSpec.from_table(top.table("hub", required=True))
        top.used.add("booms")
        raw_booms = data.get("booms", [])
        if not isinstance(raw_booms, list):
            raise ScenarioError("booms: expected an array of tables [[booms]]")
        booms = tuple(BoomSpec.from_table(_Table(b, f"booms[{i + 1}]")) for i, b in enumerate(raw_booms))
        names = [b.name for b in booms]
        if len(set(names)) != len(names):
            raise ScenarioError(f"booms: boom names must be unique, got {names}")
        kepler = orbit.kepler
        thetadot0 = float(kepler.true_anomaly_rate_radps(0.0))
        initial = InitialSpec.from_table(top.table("initial"), thetadot0)
        output = OutputSpec.from_table(top.table("output"), kepler.period_s)
        reference = ReferenceOptions.from_table(top.table("reference"))
        exudyn = ExudynOptions.from_table(top.table("exudyn"))
        criteria = parse_criteria(top.table("criteria"))
        top.finish()
        return cls(
            name=name,
            title=title,
            source=source,
            assumptions=assumptions,
            orbit=orbit,
            hub=hub,
            booms=booms,
            initial=initial,
            output=output,
            reference=reference,
            exudyn=exudyn,
            criteria=criteria,
            tags=tuple(raw_tags),
            raw=json.loads(json.dumps(dict(data), default=str)),
        )
