"""Another tool's attitude, in any common representation, converted exactly to the schema's angles and body rates
(``docs/external/attitude.md``).

A column map's ``[attitude]`` table says which of their columns hold the attitude of their body frame B relative to
their reference frame R (the scenario's inertial frame N or its orbital frame O) and in which representation
(quaternion, modified Rodrigues parameters, direction cosine matrix, Euler angles of any of the 12 sequences, or the
schema's own angles in a named convention); an optional ``[rates]`` table says where their angular velocity is,
in which unit, in which axes and relative to which frame. :func:`to_schema` turns the columns into the schema's
``roll_rad``, ``yaw_rad``, ``pitch_rad`` (B relative to O in the scenario's convention, ``docs/conventions.md``),
``omega_{x,y,z}_radps`` (omega_BN in hub axes) and the time derivatives of the three angles (what a cubic Hermite
resampling needs). Every path goes through ``C_BO``, so no representation's own singularity reaches the result;
all of it is vectorised over the samples (pure numpy).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from comparisons.core.errors import InputError
from comparisons.core.inputs import quote
from scenarios.frames import CONVENTIONS, angles_from_dcm

if TYPE_CHECKING:
    from scenarios.schema import Scenario


class AttitudeError(InputError):
    """An ``[attitude]`` or ``[rates]`` table, or their columns' values, that cannot be read as declared; the
    message names the key, or the columns and the row."""


#: representation -> number of columns
N_COLUMNS: dict[str, int] = {"quaternion": 4, "mrp": 3, "dcm": 9, "euler": 3, "schema_angles": 3}
#: representation -> its keys beyond ``representation`` and ``columns``: (required, optional)
_KEYS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "quaternion": (("scalar", "matrix", "frame"), ()),
    "mrp": (("matrix", "frame"), ()),
    "dcm": (("order", "matrix", "frame"), ()),
    "euler": (("sequence", "frame"), ("unit",)),
    "schema_angles": ((), ("convention", "unit")),
}
REPRESENTATIONS = tuple(N_COLUMNS)
#: the 12 Euler sequences: 6 Tait-Bryan (three distinct axes), 6 proper Euler (first axis = third axis)
EULER_SEQUENCES = ("123", "132", "213", "231", "312", "321", "121", "131", "212", "232", "313", "323")
FRAMES = ("inertial", "orbital")
MATRICES = ("C_BR", "C_RB")
ANGLE_UNITS: dict[str, float] = {"rad": 1.0, "deg": math.pi / 180.0}
RATE_UNITS: dict[str, float] = {"rad/s": 1.0, "deg/s": math.pi / 180.0, "rpm": 2.0 * math.pi / 60.0}
RATE_AXES = ("body", "orbital", "reference")
RATE_RELATIVE = ("inertial", "orbital")

#: |norm(q) - 1| a quaternion may be off before it is refused (within it, it is normalised). float32 exports are
#: off by <= ~2.4e-7 and text with 6 significant digits (printf's %g) by <= 1e-6 (each component within 5e-7,
#: sum |q_i| <= 2); a column of something else mapped as a quaternion is off by O(0.1-1). Normalising loses no
#: attitude accuracy: the attitude is the quaternion's direction, whose own rounding error stays in the result.
NORM_TOL = 1e-5
#: max |C C^T - I| a direction cosine matrix may be off before it is refused (within it, the nearest rotation is
#: used). float32 entries give <= ~2e-7, 6 significant digits <= 1.7e-6 (2 x 5e-7 x sqrt(3)); a wrong column
#: order or a wrong column is off by O(0.1-1).
ORTHO_TOL = 1e-5
#: |cos(middle angle)| of the scenario's convention below which its angle rates are refused: there E (the Euler
#: rate matrix, det E = +-cos(middle)) is singular to working precision, roll and pitch are no longer separately
#: defined, and the rates of the first and third angle exceed 1e6 x |omega|.
SINGULAR_COS = 1e-6


@dataclass(frozen=True)
class AttitudeSpec:
    """A parsed ``[attitude]`` table (:func:`parse_attitude`). ``columns``: their column names, in the order the
    representation takes them (read these, in this order, into :func:`to_schema`'s ``values``)."""

    representation: str
    columns: tuple[str, ...]
    frame: str = "orbital"  # their reference frame R: "inertial" (N) or "orbital" (O)
    matrix: str | None = None  # quaternion, mrp, dcm: the DCM the numbers are of, "C_BR" or "C_RB"
    scalar: str | None = None  # quaternion: "first" or "last"
    order: str | None = None  # dcm: "row" or "column" (-major)
    sequence: str | None = None  # euler: one of EULER_SEQUENCES, first rotation first
    unit: str = "rad"  # euler, schema_angles: "rad" or "deg"
    convention: str | None = None  # schema_angles: their convention; None: the scenario's own
    key: str = "attitude"

    def settings(self) -> dict[str, Any]:
        """The declared keys (what a trajectory's ``model_settings`` may record of how it was read)."""
        out: dict[str, Any] = {"representation": self.representation, "columns": list(self.columns)}
        required, optional = _KEYS[self.representation]
        for name in (*required, *optional):
            out[name] = getattr(self, name)
        return out


@dataclass(frozen=True)
class RatesSpec:
    """A parsed ``[rates]`` table (:func:`parse_rates`): their angular velocity's three components."""

    columns: tuple[str, str, str]
    unit: str = "rad/s"
    axes: str = "body"  # the axes of the components: "body" (B), "orbital" (O) or "reference" (their R)
    relative_to: str = "inertial"  # omega_BN ("inertial") or omega_BO ("orbital")
    key: str = "rates"

    def settings(self) -> dict[str, Any]:
        return {"columns": list(self.columns), "unit": self.unit, "axes": self.axes, "relative_to": self.relative_to}


@dataclass(frozen=True)
class SchemaAttitude:
    """The schema's attitude columns of every sample (``docs/trajectory.md``); a row whose attitude (or rate) values
    are not all finite is NaN in what depends on them."""

    roll_rad: NDArray[np.float64]  # (n,), wrapped to (-pi, pi] (the middle angle of the convention in [-pi/2, pi/2])
    yaw_rad: NDArray[np.float64]  # (n,), as roll
    pitch_rad: NDArray[np.float64]  # (n,), unwrapped in time
    C_BO: NDArray[np.float64]  # (n, 3, 3)
    convention: str  # the scenario's, the angles' convention
    omega_BN_B: NDArray[np.float64] | None = None  # (n, 3), rad/s: the schema's omega_{x,y,z}_radps
    angle_rates_radps: NDArray[np.float64] | None = None  # (n, 3): d/dt of (roll, yaw, pitch)


# ---------------------------------------------------------------------------------------------------- parsing


def _choice(table: Mapping[str, Any], name: str, key: str, choices: tuple[str, ...], what: str) -> str:
    value = table[name]
    if not isinstance(value, str) or value not in choices:
        raise AttitudeError(f"{key}.{name}: {what}, one of {list(choices)}, got {quote(value)}")
    return value


def _column_names(value: Any, key: str, n: int, what: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(c, str) and c for c in value):
        raise AttitudeError(f"{key}: a list of {n} column names ({what}), got {quote(value)}")
    if len(value) != n:
        raise AttitudeError(f"{key}: {n} column names ({what}), got {len(value)}: {quote(value)}")
    seen: set[str] = set()
    for c in value:
        if c in seen:
            raise AttitudeError(f"{key}: the column {quote(c)} is named twice")
        seen.add(c)
    return tuple(value)


_COLUMNS_WHAT = {
    "quaternion": "the quaternion's components in their file's order, scalar first or last as 'scalar' says",
    "mrp": "sigma_1, sigma_2, sigma_3",
    "dcm": "the matrix's 9 entries, row- or column-major as 'order' says",
    "euler": "the angles of the first, second and third rotation",
    "schema_angles": "roll, yaw, pitch",
}


def _unknown(name: Any) -> str:
    return quote(name) if not isinstance(name, str) or len(name) > 60 else name


def parse_attitude(table: Any, key: str = "attitude") -> AttitudeSpec:
    """Validate an ``[attitude]`` table (``docs/external/attitude.md``); every error names the key
    (``attitude.sequence: ...``)."""
    if not isinstance(table, Mapping):
        raise AttitudeError(f"{key}: a table (representation = ..., columns = [...], ...), got {quote(table)}")
    rep = table.get("representation")
    if rep is None:
        raise AttitudeError(f"{key}.representation: required, one of {list(REPRESENTATIONS)}")
    if isinstance(rep, list):
        raise AttitudeError(f"{key}.representation: one representation per table, got {len(rep)}: {quote(rep)}")
    if not isinstance(rep, str) or rep not in N_COLUMNS:
        raise AttitudeError(f"{key}.representation: one of {list(REPRESENTATIONS)}, got {quote(rep)}")
    required, optional = _KEYS[rep]
    own = {"representation", "columns", *required, *optional}
    every = {"representation", "columns"}.union(*(set(r) | set(o) for r, o in _KEYS.values()))
    for name in table:
        if name in own:
            continue
        if name in every:
            owners = [r for r, (req, opt) in _KEYS.items() if name in req or name in opt]
            raise AttitudeError(
                f"{key}.{name}: not a key of representation {rep!r} (it belongs to {owners}; {rep!r} takes "
                f"{sorted(own)})"
            )
        raise AttitudeError(f"{key}.{_unknown(name)}: unknown key ({rep!r} takes {sorted(own)})")
    if "columns" not in table:
        raise AttitudeError(f"{key}.columns: required, {N_COLUMNS[rep]} column names ({_COLUMNS_WHAT[rep]})")
    columns = _column_names(table["columns"], f"{key}.columns", N_COLUMNS[rep], _COLUMNS_WHAT[rep])
    for name in required:
        if name not in table:
            raise AttitudeError(f"{key}.{name}: required for representation {rep!r}")
    fields: dict[str, Any] = {}
    if "frame" in table:
        fields["frame"] = _choice(table, "frame", key, FRAMES, "their reference frame R (the scenario's N or O)")
    if "matrix" in table:
        fields["matrix"] = _choice(table, "matrix", key, MATRICES, "the direction cosine matrix the numbers are of")
    if "scalar" in table:
        fields["scalar"] = _choice(table, "scalar", key, ("first", "last"), "where the quaternion's scalar part is")
    if "order" in table:
        fields["order"] = _choice(table, "order", key, ("row", "column"), "the order of the 9 entries (-major)")
    if "sequence" in table:
        seq = table["sequence"]
        if isinstance(seq, int) and not isinstance(seq, bool):
            raise AttitudeError(f'{key}.sequence: a string such as "321" (quoted), got the number {quote(seq)}')
        fields["sequence"] = _choice(table, "sequence", key, EULER_SEQUENCES, "the axes of the rotations, in order")
    if "unit" in table:
        fields["unit"] = _choice(table, "unit", key, tuple(ANGLE_UNITS), "the angles' unit")
    if "convention" in table:
        fields["convention"] = _choice(table, "convention", key, tuple(CONVENTIONS), "their angles' convention")
    return AttitudeSpec(rep, columns, key=key, **fields)


def parse_rates(table: Any, key: str = "rates") -> RatesSpec:
    """Validate a ``[rates]`` table (``docs/external/attitude.md``); every error names the key."""
    if not isinstance(table, Mapping):
        raise AttitudeError(f"{key}: a table (columns = [...], unit, axes, relative_to), got {quote(table)}")
    known = ("columns", "unit", "axes", "relative_to")
    for name in table:
        if name not in known:
            raise AttitudeError(f"{key}.{_unknown(name)}: unknown key (known: {list(known)})")
    if "columns" not in table:
        raise AttitudeError(f"{key}.columns: required, 3 column names (the x, y, z components)")
    columns = _column_names(table["columns"], f"{key}.columns", 3, "the x, y, z components")
    fields: dict[str, Any] = {}
    if "unit" in table:
        fields["unit"] = _choice(table, "unit", key, tuple(RATE_UNITS), "the rates' unit")
    if "axes" in table:
        fields["axes"] = _choice(table, "axes", key, RATE_AXES, "the axes the components are in")
    if "relative_to" in table:
        fields["relative_to"] = _choice(
            table, "relative_to", key, RATE_RELATIVE, "the frame the angular velocity is relative to"
        )
    return RatesSpec((columns[0], columns[1], columns[2]), key=key, **fields)


# ------------------------------------------------------------------------------------ vectorised rotations


def rotation_stack(axis: int, angle_rad: ArrayLike) -> NDArray[np.float64]:
    """Frame rotations about ``axis`` (0, 1, 2) for every angle, shape ``(*angle.shape, 3, 3)``:
    ``scenarios.frames.rot1/2/3`` for arrays."""
    a = np.asarray(angle_rad, dtype=float)
    c, s = np.cos(a), np.sin(a)
    j, k = (axis + 1) % 3, (axis + 2) % 3
    R = np.zeros((*a.shape, 3, 3))
    R[..., axis, axis] = 1.0
    R[..., j, j] = c
    R[..., k, k] = c
    R[..., j, k] = s
    R[..., k, j] = -s
    return R


def dcm_from_quaternions(q: ArrayLike) -> NDArray[np.float64]:
    """``C = (q0^2 - q.q) I + 2 q q^T - 2 q0 [q x]`` of scalar-first quaternions ``(..., 4)``, normalised here
    (``scenarios.frames.dcm_from_quaternion`` for arrays; q and -q give the same C)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q0, q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    C = np.empty((*q.shape[:-1], 3, 3))
    C[..., 0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    C[..., 1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    C[..., 2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    C[..., 0, 1] = 2.0 * (q1 * q2 + q0 * q3)
    C[..., 1, 0] = 2.0 * (q1 * q2 - q0 * q3)
    C[..., 0, 2] = 2.0 * (q1 * q3 - q0 * q2)
    C[..., 2, 0] = 2.0 * (q1 * q3 + q0 * q2)
    C[..., 1, 2] = 2.0 * (q2 * q3 + q0 * q1)
    C[..., 2, 1] = 2.0 * (q2 * q3 - q0 * q1)
    return C


def dcm_from_mrps(sigma: ArrayLike) -> NDArray[np.float64]:
    """``C = I + (8 [s x]^2 - 4 (1 - s.s) [s x]) / (1 + s.s)^2`` of modified Rodrigues parameters ``(..., 3)``
    (Shuster 1993; Basilisk's ``MRP2C``), either set: a shadow set (``|s| > 1``) is first mapped to the other,
    ``-s / s.s``, the same attitude (so no value overflows: ``|s| -> inf`` is the identity, the limit)."""
    s = np.asarray(sigma, dtype=float)
    s2 = np.einsum("...i,...i->...", s, s)
    shadow = s2 > 1.0
    s = np.where(shadow[..., None], -s / np.where(shadow, s2, 1.0)[..., None], s)
    s2 = np.einsum("...i,...i->...", s, s)
    q = np.concatenate((((1.0 - s2) / (1.0 + s2))[..., None], 2.0 * s / (1.0 + s2)[..., None]), axis=-1)
    return dcm_from_quaternions(q)


def dcm_from_euler(angles_rad: ArrayLike, sequence: str) -> NDArray[np.float64]:
    """``C = R_c(a3) R_b(a2) R_a(a1)`` for ``sequence = "abc"`` (axes 1-3) and angles ``(..., 3)`` = (a1, a2, a3)
    in rotation order: successive frame rotations about the axes of the turning frame, first rotation first."""
    a = np.asarray(angles_rad, dtype=float)
    C = rotation_stack(int(sequence[0]) - 1, a[..., 0])
    for pos in (1, 2):
        C = rotation_stack(int(sequence[pos]) - 1, a[..., pos]) @ C
    return C


def dcm_from_schema_angles(
    roll_rad: ArrayLike, yaw_rad: ArrayLike, pitch_rad: ArrayLike, convention: str
) -> NDArray[np.float64]:
    """``C_BO`` of every sample: ``scenarios.frames.dcm_body_from_orbital`` for arrays."""
    value = {"roll": roll_rad, "yaw": yaw_rad, "pitch": pitch_rad}
    (n1, i), (n2, j), (n3, k) = CONVENTIONS[convention]
    return rotation_stack(k, value[n3]) @ rotation_stack(j, value[n2]) @ rotation_stack(i, value[n1])


def euler_rate_matrices(
    roll_rad: ArrayLike, yaw_rad: ArrayLike, pitch_rad: ArrayLike, convention: str
) -> NDArray[np.float64]:
    """``E`` of every sample, ``(n, 3, 3)``, with ``omega_BO_B = E [roll', yaw', pitch']``:
    ``scenarios.frames.euler_rate_matrix`` for arrays (columns roll, yaw, pitch whatever the sequence)."""
    value = {
        "roll": np.asarray(roll_rad, float),
        "yaw": np.asarray(yaw_rad, float),
        "pitch": np.asarray(pitch_rad, float),
    }
    (n1, i), (n2, j), (n3, k) = CONVENTIONS[convention]
    Rc = rotation_stack(k, value[n3])
    Rcb = Rc @ rotation_stack(j, value[n2])
    ek = np.broadcast_to(np.eye(3)[:, k], Rc.shape[:-1])
    col = {n1: Rcb[..., :, i], n2: Rc[..., :, j], n3: ek}
    return np.stack((col["roll"], col["yaw"], col["pitch"]), axis=-1)


# ------------------------------------------------------------------------------------------- conversion


def _row(where: str, spec_key: str, columns: tuple[str, ...], k: int, t_s: NDArray[np.float64] | None) -> str:
    head = f"{where}: " if where else ""
    when = f" (t = {t_s[k]:.9g} s)" if t_s is not None and k < t_s.size else ""
    shown = ", ".join(quote(c) for c in columns)
    return f"{head}{spec_key} (columns {shown}), row {k + 1}{when}"


def dcm_body_from_reference(
    spec: AttitudeSpec,
    values: ArrayLike,
    *,
    convention: str,
    where: str = "",
    t_s: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """``C_BR`` of every sample ``(n, 3, 3)`` from their columns ``values (n, k)`` (in ``spec.columns``' order;
    ``convention``: the scenario's, for ``schema_angles`` without one). A row with a non-finite value is NaN; a
    quaternion off unit norm by more than :data:`NORM_TOL`, a matrix off orthonormal by more than
    :data:`ORTHO_TOL` or with a negative determinant is an :class:`AttitudeError` naming the columns and the row
    (``where``, e.g. the file, first; ``t_s`` for the time)."""
    v = np.asarray(values, dtype=float)
    n_cols = len(spec.columns)
    if v.ndim != 2 or v.shape[1] != n_cols:
        raise ValueError(f"values: shape (n, {n_cols}) for {spec.representation}, got {v.shape}")
    t = None if t_s is None else np.asarray(t_s, dtype=float).reshape(-1)
    ok = np.isfinite(v).all(axis=1)
    v = np.where(ok[:, None], v, 0.0)  # placeholder rows (set to NaN at the end), every formula stays finite
    rep = spec.representation
    if rep == "quaternion":
        q = v if spec.scalar == "first" else v[:, [3, 0, 1, 2]]
        norm = np.linalg.norm(q, axis=1)
        bad = ok & ~(np.abs(norm - 1.0) <= NORM_TOL)
        if bad.any():
            k = int(np.argmax(bad))
            raise AttitudeError(
                f"{_row(where, spec.key, spec.columns, k, t)}: the quaternion's norm is {norm[k]:.9g}, not 1 within "
                f"{NORM_TOL:g} (are these the columns of a unit quaternion?)"
            )
        q = np.where(ok[:, None], q, [1.0, 0.0, 0.0, 0.0])
        C = dcm_from_quaternions(q)
    elif rep == "mrp":
        C = dcm_from_mrps(v)
    elif rep == "dcm":
        C = v.reshape(-1, 3, 3)
        if spec.order == "column":
            C = np.swapaxes(C, -1, -2)
        C = np.where(ok[:, None, None], C, np.eye(3))
        off = np.abs(C @ np.swapaxes(C, -1, -2) - np.eye(3)).max(axis=(1, 2))
        bad = ok & ~(off <= ORTHO_TOL)
        if bad.any():
            k = int(np.argmax(bad))
            raise AttitudeError(
                f"{_row(where, spec.key, spec.columns, k, t)}: not a rotation matrix: max |C C^T - I| = {off[k]:.3g}, "
                f"more than {ORTHO_TOL:g} (are the 9 columns the matrix's, in {spec.order}-major order?)"
            )
        det = np.linalg.det(C)
        if (det < 0).any():
            k = int(np.argmax(det < 0))
            raise AttitudeError(
                f"{_row(where, spec.key, spec.columns, k, t)}: the matrix's determinant is {det[k]:.6g} < 0: a "
                "reflection, not a rotation (a column with the wrong sign, or two columns swapped?)"
            )
        U, _, Vt = np.linalg.svd(C)  # the nearest rotation (polar factor): exact for an orthonormal C
        C = U @ Vt
    elif rep == "euler":
        C = dcm_from_euler(v * ANGLE_UNITS[spec.unit], str(spec.sequence))
    else:  # schema_angles: C_BO
        f = ANGLE_UNITS[spec.unit]
        C = dcm_from_schema_angles(v[:, 0] * f, v[:, 1] * f, v[:, 2] * f, spec.convention or convention)
    if spec.matrix == "C_RB":
        C = np.swapaxes(C, -1, -2)
    return np.where(ok[:, None, None], C, np.nan)


def _wrap_pi(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles of (-pi, pi] kept as they are, -pi (what atan2 returns for a -0.0 numerator) as +pi."""
    return np.where(a <= -np.pi, a + 2.0 * np.pi, a)


def _unwrap(angle: NDArray[np.float64], t_s: NDArray[np.float64], rate: NDArray[np.float64] | None):
    """``angle`` (wrapped) continuous in time over its finite samples: each step's whole turns chosen so that the
    step is nearest the one its rate predicts (trapezoid), or nearest zero without rates (``numpy.unwrap``)."""
    out = np.array(angle, dtype=float)
    fin = np.isfinite(out)
    idx = np.flatnonzero(fin)
    if idx.size < 2:
        return out
    a = out[idx]
    step = np.diff(a)
    predicted = np.zeros_like(step)
    if rate is not None:
        r = rate[idx]
        guess = 0.5 * (r[1:] + r[:-1]) * np.diff(t_s[idx])
        predicted = np.where(np.isfinite(guess), guess, 0.0)
    turns = np.concatenate(([0.0], np.cumsum(np.round((predicted - step) / (2.0 * np.pi)))))
    out[idx] = a + 2.0 * np.pi * turns
    return out


def to_schema(
    spec: AttitudeSpec,
    values: ArrayLike,
    t_s: ArrayLike,
    scenario: Scenario,
    rates: RatesSpec | None = None,
    rate_values: ArrayLike | None = None,
    *,
    where: str = "",
) -> SchemaAttitude:
    """Their attitude columns ``values (n, len(spec.columns))`` at the times ``t_s (n,)`` (seconds of the scenario,
    the grid's) as the schema's angles of ``scenario`` (its convention, pitch unwrapped), and with ``rates`` and
    ``rate_values (n, 3)`` (in ``rates.columns``' order, their unit) omega_BN_B and the angles' time derivatives
    (``docs/external/attitude.md`` has the formulas). Errors (:class:`AttitudeError`) name ``where``, the columns
    and the row."""
    conv = scenario.attitude.convention
    t = np.asarray(t_s, dtype=float).reshape(-1)
    v = np.asarray(values, dtype=float)
    if v.shape[:1] != t.shape:
        raise ValueError(f"values: one row per time, got {v.shape} for {t.size} times")
    C_BR = dcm_body_from_reference(spec, v, convention=conv, where=where, t_s=t)
    kep = scenario.orbit.kepler
    inertial = spec.frame == "inertial" and spec.representation != "schema_angles"
    C_BO = C_BR @ np.swapaxes(kep.dcm_orbital_from_inertial_stack(t), -1, -2) if inertial else C_BR
    roll, yaw, pitch = angles_from_dcm(C_BO, conv)
    roll, yaw, pitch = _wrap_pi(roll), _wrap_pi(yaw), _wrap_pi(pitch)
    omega_BN_B = angle_rates = None
    if rates is not None:
        w = np.asarray(rate_values, dtype=float)
        if w.shape != (t.size, 3):
            raise ValueError(f"rate_values: shape ({t.size}, 3), got {w.shape}")
        w = w * RATE_UNITS[rates.unit]
        if rates.axes == "orbital":
            w = np.einsum("nij,nj->ni", C_BO, w)
        elif rates.axes == "reference":
            w = np.einsum("nij,nj->ni", C_BR, w)
        nu_dot = kep.true_anomaly_rate_radps(t)
        omega_ON_B = C_BO[:, :, 2] * nu_dot[:, None]  # C_BO (0, 0, nu') : O turns about z0 at the true-anomaly rate
        omega_BN_B = w + omega_ON_B if rates.relative_to == "orbital" else w
        omega_BO_B = omega_BN_B - omega_ON_B
        middle = CONVENTIONS[conv][1][0]
        cos_mid = np.cos({"roll": roll, "yaw": yaw, "pitch": pitch}[middle])
        singular = np.abs(cos_mid) < SINGULAR_COS
        if singular.any():
            k = int(np.argmax(singular))
            raise AttitudeError(
                f"{_row(where, spec.key, spec.columns, k, t)}: the attitude is at the singularity of the scenario's "
                f"convention {conv!r} (|cos {middle}| = {abs(cos_mid[k]):.2g} < {SINGULAR_COS:g}): its angles' "
                "rates are not defined there"
            )
        E = euler_rate_matrices(roll, yaw, pitch, conv)
        E = np.where(np.isfinite(E), E, np.eye(3))  # a NaN row (result set NaN below) must not stop the solve
        angle_rates = np.linalg.solve(E, np.nan_to_num(omega_BO_B)[..., None])[..., 0]
        angle_rates[~np.isfinite(omega_BO_B).all(axis=1) | ~np.isfinite(pitch)] = np.nan
        pitch = _unwrap(pitch, t, angle_rates[:, 2])
    else:
        pitch = _unwrap(pitch, t, None)
    return SchemaAttitude(roll, yaw, pitch, C_BO, conv, omega_BN_B, angle_rates)
