"""One classifier of the hub's motion relative to the orbital frame: bounded libration or tumbling, and large
excursions (``docs/motion.md``).

* **tumbling**: the hub leaves the potential well it started in. Angle test (always applies): the hub x axis
  leaves the hemisphere of the local vertical (``C_BO[0,0] = cos(pitch) cos(yaw)`` changes sign: pitch through
  +-90 deg, the ridge of the gravity-gradient potential in pitch), or the hub z axis leaves the hemisphere of the
  orbit normal (``C_BO[2,2] = cos(roll) cos(yaw)`` changes sign: roll through +-90 deg, the ridge in roll; for a
  spinning hub, its spin axis turned over). A spinning hub's pitch circulates by design, so for a spinner
  (pitch outside its well at t = 0) only the spin-axis test applies.
* Energy test (Jacobi integral; applies to a rigid spacecraft with fixed lengths in a circular orbit with
  gravity, librating about the energy minimum): a Jacobi integral below the lowest saddle of the effective
  potential proves the motion bounded for all time. Above it escape is energetically possible, not certain
  (the Fig. 4 case is above it and stays in its well), so the angle test decides.
* **large excursion**: the first output time |roll| or |yaw| exceeds a threshold (60 deg by default), reported
  separately: a bounded libration can be a large excursion.

Public API: :class:`MotionClass`, :func:`classify` (trajectory + scenario), :func:`classify_angles` (arrays, for
analytic histories), :func:`excursion_time`, :func:`system_inertia`, :func:`jacobi_integral`,
:func:`separatrix`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from scenarios.criteria import DEFAULT_LARGE_EXCURSION_DEG as DEFAULT_EXCURSION_DEG
from scenarios.frames import DEFAULT_CONVENTION, dcm_body_from_orbital

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario

BOUNDED = "bounded libration"
TUMBLING = "tumbling"
#: a history that cannot show either: no finite attitude sample, or non-finite ones before any escape (a model that
#: blew up); never "bounded"
UNDETERMINED = "undetermined"

#: names of the deciding test
TEST_ROLL = "angle: roll through +-90 deg (hub z leaves the orbit-normal hemisphere)"
TEST_PITCH = "angle: pitch through +-90 deg (hub x leaves the local-vertical hemisphere)"
TEST_SPIN_AXIS = "angle: spin axis (hub z) turned past 90 deg from the orbit normal"
TEST_JACOBI = "jacobi: energy below the separatrix (bounded for all time)"
TEST_NO_ESCAPE = "angle: no escape within the run"
TEST_NO_FINITE = "undetermined: no finite attitude samples"
TEST_NON_FINITE = "undetermined: non-finite attitude samples before any escape"

#: roll and yaw below this throughout: the motion is planar (pitch only), an invariant motion of a symmetric spacecraft
PLANAR_RAD = 1e-9
#: a hub whose initial pitch rate exceeds this many times the pitch separatrix rate is spinning by design
SPIN_FACTOR = 10.0


@dataclass(frozen=True)
class MotionClass:
    """What the hub's motion is. Times are output-grid times (inf: never within the run)."""

    kind: str  # "bounded libration", "tumbling" or "undetermined" (non-finite attitude samples)
    tumbling_time_s: float  # first output time outside the initial well; inf when bounded
    large_excursion_time_s: float  # first output time |roll| or |yaw| > large_excursion_deg; inf if never
    large_excursion_deg: float
    test: str  # the test that decided (TEST_* above)
    spinning: bool  # pitch outside its well at t = 0 (a spinning hub): only the spin-axis test applies
    evidence: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def tumbling(self) -> bool:
        return self.kind == TUMBLING

    @property
    def large_excursion(self) -> bool:
        return math.isfinite(self.large_excursion_time_s)

    def as_dict(self) -> dict[str, Any]:
        """Plain fields (for metrics.json and reports); infinite times stay float('inf')."""
        return {"kind": self.kind, "tumbling": self.tumbling, "tumbling_time_s": self.tumbling_time_s,
                "large_excursion": self.large_excursion, "large_excursion_time_s": self.large_excursion_time_s,
                "large_excursion_deg": self.large_excursion_deg, "test": self.test, "spinning": self.spinning,
                "evidence": dict(self.evidence)}  # fmt: skip

    def summary(self) -> str:
        """One line: kind, tumbling time, large excursion, deciding test."""
        parts = [self.kind + (f" at t = {self.tumbling_time_s:.0f} s" if self.tumbling else "")]
        if self.large_excursion:
            limit, when = self.large_excursion_deg, self.large_excursion_time_s
            parts.append(f"large excursion (> {limit:g} deg) at t = {when:.0f} s")
        return "; ".join(parts) + f" [{self.test}]"


# --------------------------------------------------------------------------- geometry and energy
def system_inertia(scenario: Scenario, t_s: float = 0.0) -> NDArray[np.float64]:
    """Inertia of the whole spacecraft (hub, deployed booms undeformed, stowed point masses, tip bodies) about the
    system CM at time ``t_s``, hub components [kg m^2].

    The deployed material of a boom is sigma in [0, L] (docs/conventions.md, "Material coordinate"), at arc length
    s = L - sigma from O_i: its moments ``int rho s^k ds`` follow from the material moments m_p = int rho sigma^p."""
    mass = scenario.hub.mass_kg
    first = np.zeros(3)
    J = scenario.hub.inertia.copy()
    eye = np.eye(3)
    for b in scenario.booms:
        a, d = np.array(b.attach_m), np.array(b.direction)
        L = float(b.length_m_at(t_s))
        m0, m1, m2 = (b.material_moment_kgm(0.0, L, p) for p in range(3))
        s0, s1, s2 = m0, L * m0 - m1, L * L * m0 - 2.0 * L * m1 + m2  # int rho ds, int rho s ds, int rho s^2 ds
        stowed = b.material_mass_kg(L, b.length_final_m)
        second = np.outer(a, a) * s0 + (np.outer(a, d) + np.outer(d, a)) * s1 + np.outer(d, d) * s2
        J += np.trace(second) * eye - second + stowed * (a @ a * eye - np.outer(a, a))
        mass += s0 + stowed
        first += a * s0 + d * s1 + stowed * a
        if b.has_tip_body:  # a point mass at the material tip plus its own principal moments (boom axes)
            r = a + L * d
            J += b.tip_mass_kg * (r @ r * eye - np.outer(r, r))
            C = b.axes_B.T
            J += C @ np.diag(b.tip_inertia_kgm2) @ C.T
            mass += b.tip_mass_kg
            first += b.tip_mass_kg * r
    c = first / mass
    return J - mass * (c @ c * eye - np.outer(c, c))


def _dcm_columns(
    roll: NDArray, yaw: NDArray, pitch: NDArray, convention: str = DEFAULT_CONVENTION
) -> tuple[NDArray, NDArray]:
    """Local vertical x0 and orbit normal z0 in hub components, (n, 3) each (columns 0 and 2 of C_BO), from the
    angles of the given attitude convention (``scenarios.frames``)."""
    if convention == DEFAULT_CONVENTION:  # closed form of the library's sequence (fast on long histories)
        cr, sr, cy, sy, cp, sp = np.cos(roll), np.sin(roll), np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
        x0 = np.stack((cp * cy, -sp * cy, sy), axis=-1)
        # C_BO e3 = R3(pitch) R2(yaw) [0, sin roll, cos roll]
        v = np.stack((-sy * cr, sr, cy * cr), axis=-1)
        z0 = np.stack((cp * v[:, 0] + sp * v[:, 1], -sp * v[:, 0] + cp * v[:, 1], v[:, 2]), axis=-1)
        return x0, z0
    C = np.stack([dcm_body_from_orbital(a, b, c, convention) for a, b, c in zip(roll, yaw, pitch)])
    return C[:, :, 0], C[:, :, 2]


def jacobi_integral(
    roll_rad: ArrayLike,
    yaw_rad: ArrayLike,
    pitch_rad: ArrayLike,
    omega_radps: ArrayLike,
    inertia_kgm2: ArrayLike,
    orbital_rate_radps: float,
    convention: str = DEFAULT_CONVENTION,
) -> NDArray[np.float64]:
    """Jacobi integral of a rigid body in a circular orbit, per sample [J]:
    ``J = 1/2 w_BO.I w_BO + n^2 (3/2 x0.I x0 - 1/2 z0.I z0)``, ``w_BO = w_BN - n z0`` (hub components); the angles
    in the given attitude convention."""
    roll, yaw, pitch = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (roll_rad, yaw_rad, pitch_rad))
    x0, z0 = _dcm_columns(roll, yaw, pitch, convention)
    I = np.asarray(inertia_kgm2, dtype=float)
    n = float(orbital_rate_radps)
    w = np.atleast_2d(np.asarray(omega_radps, dtype=float)) - n * z0
    quad = lambda u: np.einsum("ni,ij,nj->n", u, I, u)  # noqa: E731
    return 0.5 * quad(w) + n * n * (1.5 * quad(x0) - 0.5 * quad(z0))


def separatrix(inertia_kgm2: ArrayLike, orbital_rate_radps: float, planar: bool = False) -> dict[str, Any]:
    """Critical values of the effective potential ``U = n^2 (3/2 x0.I x0 - 1/2 z0.I z0)`` on the attitudes.

    Its critical points are the 24 attitudes with x0 and z0 along principal axes; U = n^2 (3/2 I_a - 1/2 I_b) for
    x0 along axis a, z0 along axis b. The reference equilibrium is the one nearest the hub axes (x0 along the
    principal axis nearest hub x, z0 nearest hub z). Returns ``minimum`` (whether it is the energy minimum: least
    inertia along the vertical, largest along the normal), ``U_eq_J``, ``U_sep_J`` (the lowest other critical
    value: the saddle the motion must cross to leave the well) and ``saddle``. ``planar``: the motion stays in the
    orbit plane (pitch only, an invariant motion), so only the attitudes with z0 along the same axis count: the
    saddle is pitch 90 deg."""
    I = np.asarray(inertia_kgm2, dtype=float)
    n2 = float(orbital_rate_radps) ** 2
    lam, vec = np.linalg.eigh(I)
    a = int(np.argmax(np.abs(vec[0, :])))  # principal axis nearest hub x
    b = int(np.argmax(np.abs(np.where(np.arange(3) == a, 0.0, vec[2, :]))))  # nearest hub z, other than a
    value = {(i, j): n2 * (1.5 * lam[i] - 0.5 * lam[j]) for i in range(3) for j in range(3) if i != j}
    minimum = a == 0 and b == 2
    others = {k: v for k, v in value.items() if k != (a, b) and (not planar or k[1] == b)}
    key = min(others, key=others.get)
    names = {(0, 1): "roll 90 deg (the intermediate axis along the orbit normal)",
             (1, 2): "pitch 90 deg (the intermediate axis along the local vertical)"}  # fmt: skip
    return {"minimum": minimum, "U_eq_J": value[(a, b)], "U_sep_J": others[key],
            "saddle": names.get(key, f"x0 along principal axis {key[0]}, z0 along {key[1]}"),
            "principal_inertias_kgm2": [float(x) for x in lam]}  # fmt: skip


# --------------------------------------------------------------------------- tests
def _first_sign_change(t: NDArray, c: NDArray) -> float:
    """First output time at which c has left the sign it had at t = 0 (crossed zero), else inf."""
    s0 = np.sign(c[0]) if c[0] != 0.0 else 1.0
    out = np.nonzero(np.sign(c) == -s0)[0]
    return float(t[out[0]]) if out.size else math.inf


def _crossings(c: NDArray) -> int:
    """Number of sign changes of c between output samples."""
    sign = np.sign(c)
    sign = sign[sign != 0]
    return int(np.count_nonzero(sign[1:] != sign[:-1]))


def excursion_time(
    t_s: ArrayLike, angles_rad: dict[str, ArrayLike], threshold_deg: float = DEFAULT_EXCURSION_DEG
) -> float:
    """First output time at which any of the given angles exceeds the threshold in magnitude (pitch compared
    wrapped to (-pi, pi]), else inf: the large-excursion time."""
    t = np.asarray(t_s, dtype=float)
    limit = math.radians(threshold_deg)
    over = np.zeros(t.shape, dtype=bool)
    for name, values in angles_rad.items():
        v = np.asarray(values, dtype=float)
        if name.startswith("pitch"):
            v = np.pi - np.mod(np.pi - v, 2.0 * np.pi)
        over |= np.abs(v) > limit
    return float(t[int(np.argmax(over))]) if over.any() else math.inf


def classify_angles(
    t_s: ArrayLike,
    roll_rad: ArrayLike,
    yaw_rad: ArrayLike,
    pitch_rad: ArrayLike,
    *,
    spinning: bool = False,
    omega_radps: ArrayLike | None = None,
    inertia_kgm2: ArrayLike | None = None,
    orbital_rate_radps: float | None = None,
    large_excursion_deg: float = DEFAULT_EXCURSION_DEG,
    jacobi_reason: str = "",
    period_s: float | None = None,
    convention: str = DEFAULT_CONVENTION,
) -> MotionClass:
    """Classify an attitude history (angles of docs/conventions.md in the given attitude convention, output-grid
    times). The large excursion is measured on these roll and yaw; the tumbling tests use C_BO, whatever the
    convention.

    ``spinning``: the hub spins about its z axis by design (its pitch circulates), so only the spin-axis test
    applies. The Jacobi test runs when ``omega_radps`` (n, 3), ``inertia_kgm2`` and ``orbital_rate_radps`` are
    given: the caller asserts a rigid, fixed-length spacecraft in a circular orbit with gravity (else pass
    ``jacobi_reason``, why it does not apply, for the evidence)."""
    t = np.asarray(t_s, dtype=float)
    roll, yaw, pitch = (np.asarray(a, dtype=float) for a in (roll_rad, yaw_rad, pitch_rad))
    finite = np.isfinite(roll) & np.isfinite(yaw) & np.isfinite(pitch)
    if not finite.any():
        ev = {"spinning": bool(spinning), "finite_samples": 0, "samples": int(t.size)}
        return MotionClass(UNDETERMINED, math.inf, math.inf, large_excursion_deg, TEST_NO_FINITE, bool(spinning), ev)
    if not finite.all():  # classify what is finite; a blow-up before any escape leaves the motion undetermined
        k = int(np.argmax(~finite))
        head = classify_angles(
            t[:k], roll[:k], yaw[:k], pitch[:k], spinning=spinning, large_excursion_deg=large_excursion_deg,
            jacobi_reason="non-finite attitude samples", period_s=period_s, convention=convention,
        ) if k else None  # fmt: skip
        first = float(t[k]) if t.size == roll.size else math.nan
        if head is not None and head.tumbling:
            head.evidence["non_finite_from_s"] = first
            return head
        ev = {"spinning": bool(spinning), "finite_samples": int(finite.sum()), "samples": int(t.size),
              "non_finite_from_s": first}  # fmt: skip
        excursion = head.large_excursion_time_s if head is not None else math.inf
        return MotionClass(UNDETERMINED, math.inf, excursion, large_excursion_deg, TEST_NON_FINITE, bool(spinning), ev)
    x0, z0 = _dcm_columns(roll, yaw, pitch, convention)
    vertical, normal = x0[:, 0], z0[:, 2]  # C_BO[0,0] and C_BO[2,2]
    t_roll = _first_sign_change(t, normal)
    t_pitch = math.inf if spinning else _first_sign_change(t, vertical)
    wrapped_pitch = np.pi - np.mod(np.pi - pitch, 2.0 * np.pi)
    deg = 180.0 / math.pi
    ev: dict[str, Any] = {
        "spinning": bool(spinning),
        "max_roll_deg": float(np.abs(roll).max() * deg),
        "max_yaw_deg": float(np.abs(yaw).max() * deg),
        "max_pitch_deg": None if spinning else float(np.abs(wrapped_pitch).max() * deg),
        "max_normal_tilt_deg": float(np.degrees(np.arccos(np.clip(normal, -1, 1))).max()),
        "max_vertical_tilt_deg": None if spinning else float(np.degrees(np.arccos(np.clip(vertical, -1, 1))).max()),
        "roll_escape_s": t_roll,
        "pitch_escape_s": t_pitch,
        # ridge crossings on the output grid: 1 = out and not back within the run, > 1 = back and forth
        "roll_ridge_crossings": _crossings(normal),
        "pitch_ridge_crossings": 0 if spinning else _crossings(vertical),
        "duration_s": float(t[-1]),
    }
    t_escape = min(t_roll, t_pitch)
    excursion = excursion_time(t, {"roll_rad": roll, "yaw_rad": yaw}, large_excursion_deg)
    if math.isfinite(t_escape):
        k = int(np.searchsorted(t, t_escape))
        ev.update(escape_time_s=t_escape, escape_roll_deg=float(roll[k] * deg), escape_yaw_deg=float(yaw[k] * deg),
                  escape_pitch_deg=float(wrapped_pitch[k] * deg))  # fmt: skip
        if period_s:
            ev["escape_orbits"] = t_escape / period_s
    # energy test
    jacobi_applies = omega_radps is not None and inertia_kgm2 is not None and orbital_rate_radps is not None
    below = False
    if jacobi_applies and not spinning:
        # a motion in the orbit plane (roll and yaw zero throughout) is invariant: only the pitch saddle counts
        planar = bool(np.abs(roll).max() <= PLANAR_RAD and np.abs(yaw).max() <= PLANAR_RAD)
        sep = separatrix(inertia_kgm2, float(orbital_rate_radps), planar=planar)
        ev["planar"] = planar
        if not sep["minimum"]:
            jacobi_applies = False
            jacobi_reason = "the nominal equilibrium is not the minimum of the effective potential"
        else:
            J = jacobi_integral(roll, yaw, pitch, omega_radps, inertia_kgm2, float(orbital_rate_radps), convention)
            depth = sep["U_sep_J"] - sep["U_eq_J"]
            # a well of zero depth (two equal principal inertias: the saddle is the equilibrium turned about the
            # symmetry axis) bounds nothing: the ratio is infinite
            ratio = float((J[0] - sep["U_eq_J"]) / depth) if depth > 0.0 else math.inf
            below = ratio < 1.0
            drift = float(np.abs(J - J[0]).max() / depth) if depth > 0.0 else math.inf
            ev.update(jacobi_J=float(J[0]), separatrix_J=float(sep["U_sep_J"]), equilibrium_J=float(sep["U_eq_J"]),
                      energy_over_separatrix=ratio, separatrix_saddle=sep["saddle"],
                      jacobi_drift_over_depth=drift)  # fmt: skip
    elif spinning:
        jacobi_applies, jacobi_reason = False, "spinning hub: the pitch is outside its well by design"
    ev["jacobi_applies"] = bool(jacobi_applies)
    if not jacobi_applies:
        ev["jacobi_reason"] = jacobi_reason or "no rates, inertia or orbital rate given"
    if math.isfinite(t_escape):
        test = TEST_SPIN_AXIS if spinning else TEST_ROLL if t_roll <= t_pitch else TEST_PITCH
        if below:
            ev["note"] = "escape observed although the Jacobi integral is below the separatrix (not conserved?)"
        return MotionClass(TUMBLING, t_escape, excursion, large_excursion_deg, test, bool(spinning), ev)
    test = TEST_JACOBI if below else TEST_NO_ESCAPE
    if jacobi_applies and not below:
        ev["note"] = "energy above the separatrix: escape is possible but was not seen within the run"
    return MotionClass(BOUNDED, math.inf, excursion, large_excursion_deg, test, bool(spinning), ev)


def is_spinning(scenario: Scenario) -> bool:
    """Whether the hub spins about its z axis by design: its initial pitch rate exceeds ``SPIN_FACTOR`` times the
    pitch separatrix rate ``theta' sqrt(3 (I_y - I_x) / I_z)`` (at least theta'), so the gravity-gradient potential
    only modulates the spin. A pitch kicked just over the ridge is a gravity-gradient libration that tumbles."""
    I = system_inertia(scenario, 0.0)
    n = float(scenario.orbit.kepler.true_anomaly_rate_radps(0.0))
    critical = n * math.sqrt(max(3.0 * (I[1, 1] - I[0, 0]) / I[2, 2], 1.0))
    return abs(scenario.initial.pitch_rate_radps) > SPIN_FACTOR * critical


def jacobi_applicability(scenario: Scenario) -> str:
    """Empty if the Jacobi integral is conserved for this scenario (rigid booms, fixed lengths, circular orbit,
    gravity on), else the reason it is not."""
    if not scenario.orbit.gravity:
        return "no gravity: no potential well"
    if scenario.orbit.eccentricity != 0.0:
        return "eccentric orbit: the Jacobi integral is not conserved"
    if not all(b.profile.is_fixed for b in scenario.booms):
        return "deploying booms: the inertia changes, the Jacobi integral is not conserved"
    if not all(b.rigid for b in scenario.booms):
        return "flexible booms: the elastic and relative kinetic energy are not in the trajectory schema"
    return ""


def classify(
    df: pd.DataFrame,
    scenario: Scenario,
    large_excursion_deg: float = DEFAULT_EXCURSION_DEG,
    spinning: bool | None = None,
) -> MotionClass:
    """Classify a trajectory (docs/trajectory.md) of the given scenario. ``spinning=None`` decides from the
    initial state (:func:`is_spinning`)."""
    spin = is_spinning(scenario) if spinning is None else bool(spinning)
    reason = jacobi_applicability(scenario)
    kw: dict[str, Any] = {}
    if not reason:
        kw = {
            "omega_radps": df[["omega_x_radps", "omega_y_radps", "omega_z_radps"]].to_numpy(),
            "inertia_kgm2": system_inertia(scenario),
            "orbital_rate_radps": scenario.orbit.kepler.mean_motion_radps,
        }
    period = scenario.orbit.kepler.period_s
    m = classify_angles(df.t_s.to_numpy(), df.roll_rad.to_numpy(), df.yaw_rad.to_numpy(), df.pitch_rad.to_numpy(),
                           spinning=spin, large_excursion_deg=large_excursion_deg, jacobi_reason=reason,
                           period_s=period, convention=scenario.attitude.convention, **kw)  # fmt: skip
    # whether the zero attitude is a well at all, with the lengths at the end of the run (a hub whose long axis
    # is not along the local vertical leaves it by falling into another well: reported as tumbling)
    end = float(df.t_s.iloc[-1])
    nominal = bool(separatrix(system_inertia(scenario, end), scenario.orbit.kepler.mean_motion_radps)["minimum"])
    m.evidence["nominal_minimum"] = nominal
    if not nominal and not spin:
        m.evidence["note"] = ("the zero attitude is not a minimum of the effective potential at the final lengths "
                              "(hub x is not the axis of least inertia or hub z not that of the largest): it is "
                              "no well, leaving it is a fall to another equilibrium")  # fmt: skip
    return m
