"""An export on its own times resampled onto the scenario's output grid (``docs/external/resampling.md``).

Every model is compared on ``Scenario.times_s()``. An export on that grid (within :func:`grid_tolerance_s`) is
returned unchanged; one holding every grid time among its samples gives those samples; any other is interpolated:
a channel with its time derivative given by cubic Hermite, the others by PCHIP (monotone on every interval: no
overshoot between samples). Each interpolated channel carries an error estimate (the largest difference on the
grid between the primary interpolant and a more accurate or more cautious secondary) and is refused, by name, when
it is sampled too coarsely for its own frequency content (or the frequency the caller expects).

The times it takes are the scenario's: ``comparisons.external.times`` turns their times and epochs into them.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import quote
from comparisons.core.metrics import scale_floor
from comparisons.external.resolution import HERMITE, PCHIP, coarse_message, unresolved
from scenarios import trajectory as schema
from scenarios.criteria import DEFAULT_LIMITS

#: the methods a channel can be resampled by (``Resampled.method``)
ON_GRID = "on grid"  # the export's times are the grid: values unchanged
GRID_SAMPLES = "grid samples"  # the export holds every grid time among more: those samples, unchanged
#: fewest samples an interpolated export may have: the not-a-knot spline of the error estimate is a true cubic
MIN_SAMPLES = 4
#: the share of a check's default limit resampling may take (docs/external/resampling.md, "What may be spent")
BUDGET_SHARE = 0.1
#: the weight of the fourth difference in PCHIP's error estimate: a slope kink's PCHIP error is at most 1/3 of the
#: largest |fourth difference| around it, whatever the kink's position (derived in the doc); 1/2 leaves a margin 1.5
KINK_GUARD = 0.5


class ResamplingError(InputError):
    """An export that cannot be resampled onto the scenario's grid; the message names the channel, row or time."""


@dataclass(frozen=True)
class Resampled:
    """Channels on the grid, each with the estimate of its resampling error (its unit; 0 where nothing was
    interpolated) and how it was resampled (``ON_GRID``, ``GRID_SAMPLES``, ``HERMITE``, ``PCHIP``)."""

    values: dict[str, np.ndarray]
    error_estimate: dict[str, float]
    method: dict[str, str]
    #: the longest source step holding a grid time that was interpolated (0 when none was)
    max_step_s: float = 0.0
    #: each channel's scale (its peak |value|, floored by its kind as the metrics floor it), for relative errors
    scale: dict[str, float] = field(default_factory=dict)

    def evidence(self, channel: str) -> str:
        """How ``channel`` came onto the grid, in words a check's evidence can carry."""
        method = self.method[channel]
        if method == ON_GRID:
            return "on the scenario's grid as exported (not resampled)"
        if method == GRID_SAMPLES:
            return "the export's samples at the grid times (not interpolated)"
        err, scale = self.error_estimate[channel], self.scale.get(channel, math.nan)
        rel = f" ({err / scale:.2%} of its scale {scale:.3g})" if scale > 0 else ""
        return f"resampled by {method} from steps up to {self.max_step_s:.3g} s: estimated error {err:.3g}{rel}"


# --- tolerances and the resolution criterion -----------------------------------------------------------------------


def grid_tolerance_s(t_grid_s: np.ndarray) -> float:
    """How far a time may be from a grid time and count as it: ``1e-9 * max(1, |t_end|) + 1e-6 * step`` (the
    tolerance the on-grid reader has always used)."""
    t = np.asarray(t_grid_s, dtype=float)
    step = float(t[1] - t[0]) if t.size > 1 else 0.0
    return 1e-9 * max(1.0, abs(float(t[-1]))) + 1e-6 * step


def default_allowed_error(channel: str, scale: float) -> float:
    """The error resampling may add to ``channel`` (its unit): BUDGET_SHARE of its default check
    (``scenarios.criteria.DEFAULT_LIMITS``): a normalized limit times ``scale``, or an absolute one (lengths,
    1 mm); a channel no default names gets the tightest normalized default (H's 1 %)."""
    for pattern, limit in DEFAULT_LIMITS.items():
        if fnmatch.fnmatchcase(channel, pattern):
            if limit.normalized is not None:
                return BUDGET_SHARE * limit.normalized * scale
            if limit.max_abs is not None:
                return BUDGET_SHARE * limit.max_abs
    tightest = min(lim.normalized for lim in DEFAULT_LIMITS.values() if lim.normalized is not None)
    return BUDGET_SHARE * tightest * scale


# --- the resampling ------------------------------------------------------------------------------------------------


def _prefix(where: str) -> str:
    return f"{where}: " if where else ""


def _times(t: object, what: str, where: str) -> np.ndarray:
    """A 1-D strictly increasing finite time array, or a ResamplingError naming the row and times."""
    try:
        arr = np.array(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ResamplingError(f"{_prefix(where)}{what}: not numbers ({type(exc).__name__})") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ResamplingError(f"{_prefix(where)}{what}: a column of times, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        k = int(np.argmax(bad))
        raise ResamplingError(f"{_prefix(where)}{what}: row {k + 1}: the time is {arr[k]}, not a finite number")
    back = np.diff(arr) <= 0.0
    if back.any():
        k = int(np.argmax(back))
        raise ResamplingError(
            f"{_prefix(where)}{what}: row {k + 2}: t = {arr[k + 1]:.9g} s is not after row {k + 1}'s "
            f"t = {arr[k]:.9g} s: the times must increase strictly"
        )
    return arr


def _column(values: object, name: str, n: int, where: str) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ResamplingError(f"{_prefix(where)}{name}: not numbers ({type(exc).__name__})") from None
    if arr.shape != (n,):
        raise ResamplingError(f"{_prefix(where)}{name}: {arr.shape} values for {n} times")
    return arr


def _finite(arr: np.ndarray, name: str, t: np.ndarray, where: str) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        k = int(np.argmax(bad))
        raise ResamplingError(
            f"{_prefix(where)}{name}: row {k + 1} (t = {t[k]:.9g} s) is {arr[k]}: a sample that is not a finite "
            f"number cannot be interpolated"
        )


def _match(t_src: np.ndarray, t_grid: np.ndarray, tol: float) -> np.ndarray:
    """For every grid time, the index of the source sample within ``tol`` of it, or -1."""
    k = np.searchsorted(t_src, t_grid)
    lo, hi = np.clip(k - 1, 0, t_src.size - 1), np.clip(k, 0, t_src.size - 1)
    near = np.where(np.abs(t_src[lo] - t_grid) <= np.abs(t_src[hi] - t_grid), lo, hi)
    return np.where(np.abs(t_src[near] - t_grid) <= tol, near, -1)


def quintic_hermite(t: np.ndarray, y: np.ndarray, dy: np.ndarray, ddy: np.ndarray, tq: np.ndarray) -> np.ndarray:
    """The quintic Hermite interpolant of values, first and second derivatives at ``t``, evaluated at ``tq``
    (tested against scipy's ``BPoly.from_derivatives``)."""
    j = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, t.size - 2)
    h = t[j + 1] - t[j]
    u = (tq - t[j]) / h
    u2, u3 = u * u, u * u * u
    u4, u5 = u3 * u, u3 * u2
    h0 = 1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5
    h1 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5
    h2 = 0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5)
    h3 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5
    h4 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5
    h5 = 0.5 * (u3 - 2.0 * u4 + u5)
    return (
        y[j] * h0 + h * dy[j] * h1 + h * h * ddy[j] * h2 + y[j + 1] * h3 + h * dy[j + 1] * h4 + h * h * ddy[j + 1] * h5
    )


def kink_guard(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per interval ``[t_j, t_j+1]``, the largest ``|fourth difference|`` of the samples around it:
    ``24 |y[t_i..t_i+4]| ((t_i+4 - t_i)/4)^4`` over the four spans holding the interval (``|Delta^4 y|`` on even
    steps); 0 with fewer than five samples."""
    n = t.size
    out = np.zeros(max(n - 1, 0))
    if n < 5:
        return out
    dd = np.array(y, dtype=float)
    for k in range(1, 5):
        dd = (dd[1:] - dd[:-1]) / (t[k:] - t[:-k])
    d4 = 24.0 * np.abs(dd) * ((t[4:] - t[:-4]) / 4.0) ** 4  # span i covers intervals i .. i+3
    padded = np.concatenate([np.zeros(3), d4, np.zeros(3)])
    windows = np.lib.stride_tricks.sliding_window_view(padded, 4)  # interval j: spans j-3 .. j
    return windows.max(axis=1)[: n - 1]


def _interpolate(
    method: str, t: np.ndarray, y: np.ndarray, dy: np.ndarray | None, tq: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The primary interpolant at ``tq`` and the pointwise error estimate (docs/external/resampling.md)."""
    from scipy.interpolate import CubicHermiteSpline, CubicSpline, PchipInterpolator

    if method == HERMITE:
        primary = CubicHermiteSpline(t, y, dy)(tq)
        ddy = CubicSpline(t, dy)(t, 1)  # not-a-knot; at the knots O(h^4) (superconvergent), so the quintic is O(h^6)
        return primary, np.abs(primary - quintic_hermite(t, y, dy, ddy, tq))
    primary = PchipInterpolator(t, y)(tq)
    spline = CubicSpline(t, y)(tq)  # not-a-knot, O(h^4) where the data are smooth
    j = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, t.size - 2)
    return primary, np.maximum(np.abs(primary - spline), KINK_GUARD * kink_guard(t, y)[j])


def resample(
    t_src_s: object,
    channels: Mapping[str, object],
    t_grid_s: object,
    *,
    derivatives: Mapping[str, object] | None = None,
    expected_radps: Mapping[str, float | Sequence[float]] | None = None,
    allowed: Mapping[str, float] | None = None,
    where: str = "",
) -> Resampled:
    """``channels`` sampled at ``t_src_s`` (scenario seconds) on the grid ``t_grid_s``.

    ``derivatives``: d(channel)/dt at the same times (per second) for the channels interpolated by cubic Hermite;
    ``expected_radps``: frequencies a channel may carry whatever its samples show (a boom's bending frequency);
    ``allowed``: the error resampling may add per channel, in its unit (default :func:`default_allowed_error`).
    Channels of kind "angle" are interpolated unwrapped (and put back in (-pi, pi] when every sample was in it).
    Raises ResamplingError naming the channel, row or time (docs/external/resampling.md, "Refusals").
    """
    derivatives = dict(derivatives or {})
    expected = dict(expected_radps or {})
    allowed = dict(allowed or {})
    t = _times(t_src_s, "the export's time column", where)
    grid = _times(t_grid_s, "the scenario's grid", where)
    n = t.size
    cols = {name: _column(v, name, n, where) for name, v in channels.items()}
    for name in [*derivatives, *expected, *allowed]:
        if name not in cols:
            raise ResamplingError(f"{_prefix(where)}{name}: a derivative, frequency or allowance of no channel")
    for name, w in expected.items():
        ws = [w] if isinstance(w, (int, float)) else list(w)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0 for v in ws):
            raise ResamplingError(f"{_prefix(where)}{name}: expected frequencies are positive rad/s, got {quote(w)}")
        expected[name] = [float(v) for v in ws]
    for name, a in allowed.items():
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not (math.isfinite(a) and a > 0):
            raise ResamplingError(f"{_prefix(where)}{name}: the allowed error is a positive number, got {quote(a)}")
    tol = grid_tolerance_s(grid)
    if n == grid.size and bool(np.all(np.abs(t - grid) <= tol)):
        return Resampled({c: v.copy() for c, v in cols.items()}, dict.fromkeys(cols, 0.0), dict.fromkeys(cols, ON_GRID))
    match = _match(t, grid, tol)
    if bool(np.all(match >= 0)):
        return Resampled(
            {c: v[match] for c, v in cols.items()}, dict.fromkeys(cols, 0.0), dict.fromkeys(cols, GRID_SAMPLES)
        )
    # interpolation: the grid must lie within the export's span (what lies within tol of an end matched it)
    if grid[0] < t[0] - tol or grid[-1] > t[-1] + tol:
        end = "start" if grid[0] < t[0] - tol else "end"
        by = t[0] - grid[0] if end == "start" else grid[-1] - t[-1]
        raise ResamplingError(
            f"{_prefix(where)}the export covers t = {t[0]:.9g} to {t[-1]:.9g} s, the scenario's grid {grid[0]:.9g} "
            f"to {grid[-1]:.9g} s: resampling would extrapolate past the export's {end} by {by:.3g} s (more than the "
            f"tolerance {tol:.3g} s); export the grid's whole span, or map the time with an offset"
        )
    if n < MIN_SAMPLES:
        raise ResamplingError(
            f"{_prefix(where)}{n} samples (t = {t[0]:.9g} to {t[-1]:.9g} s): resampling onto the grid needs at "
            f"least {MIN_SAMPLES} (a cubic and its error estimate)"
        )
    off = match < 0
    tq = grid[off]
    j = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, n - 2)
    needed = np.zeros(n - 1, dtype=bool)
    needed[j] = True
    steps = np.diff(t)
    max_step = float(steps[needed].max())
    values: dict[str, np.ndarray] = {}
    errors: dict[str, float] = {}
    methods: dict[str, str] = {}
    scales: dict[str, float] = {}
    for name, y in cols.items():
        _finite(y, name, t, where)
        dy = None
        if name in derivatives:
            dy = _column(derivatives[name], f"d({name})/dt", n, where)
            _finite(dy, f"d({name})/dt", t, where)
        method = HERMITE if dy is not None else PCHIP
        angle = schema.column_kind(name) == "angle"
        wrapped = angle and bool(np.all(np.abs(y) <= np.pi))
        y_use = np.unwrap(y) if angle else y
        scale = max(float(np.max(np.abs(y))), scale_floor(name))  # as the metrics scale it (docs/comparisons.md)
        limit = float(allowed[name]) if name in allowed else default_allowed_error(name, scale)
        peak = unresolved(t, y_use, needed, method, limit, scale, expected.get(name, ()))
        if peak is not None:
            raise ResamplingError(coarse_message(name, peak, method, limit, scale, where))
        primary, estimate = _interpolate(method, t, y_use, dy, tq)
        if wrapped:  # back into (-pi, pi], touching only what left it
            out_of = (primary > np.pi) | (primary <= -np.pi)
            primary[out_of] = np.pi - np.mod(np.pi - primary[out_of], 2.0 * np.pi)
        out = np.empty(grid.size)
        out[~off] = y[match[~off]]
        out[off] = primary
        values[name], errors[name], methods[name], scales[name] = out, float(estimate.max()), method, scale
    return Resampled(values, errors, methods, max_step, scales)
