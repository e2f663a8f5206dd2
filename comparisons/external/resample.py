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
from scenarios import trajectory as schema
from scenarios.criteria import DEFAULT_LIMITS

#: the methods a channel can be resampled by (``Resampled.method``)
ON_GRID = "on grid"  # the export's times are the grid: values unchanged
GRID_SAMPLES = "grid samples"  # the export holds every grid time among more: those samples, unchanged
HERMITE = "cubic Hermite"  # values and the derivative given (scipy CubicHermiteSpline)
PCHIP = "PCHIP"  # values only (scipy PchipInterpolator)
#: fewest samples an interpolated export may have: the not-a-knot spline of the error estimate is a true cubic
MIN_SAMPLES = 4
#: the share of a check's default limit resampling may take (docs/external/resampling.md, "What may be spent")
BUDGET_SHARE = 0.1
#: the weight of the fourth difference in PCHIP's error estimate: a slope kink's PCHIP error is at most 1/3 of the
#: largest |fourth difference| around it, whatever the kink's position (derived in the doc); 1/2 leaves a margin 1.5
KINK_GUARD = 0.5
#: window of the local spectrum: this many periods of the slowest frequency that could matter, 32 to 512 samples
WINDOW_PERIODS = 4
MIN_WINDOW, MAX_WINDOW = 32, 512
#: frequencies scanned per cycle-per-window (zero padding of the windowed transform)
OVERSAMPLE = 4
#: components extracted per window (strongest first) before what is left counts as resolved
MAX_COMPONENTS = 6
#: samples analysed at once (windows times their width): bounds the memory of the spectra, whatever the export's size
WINDOW_CHUNK = 100_000
#: a scan holds at most this many complex numbers at once (memory bound of the windowed transforms)
SCAN_CHUNK = 2_000_000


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


def sine_error(method: str, x: float | np.ndarray) -> float | np.ndarray:
    """The largest error of ``method`` on a unit sine sampled every h, ``x = omega h`` (over every phase and point):
    PCHIP ``1 - cos(x/2)`` (the flattened peak: PCHIP's slope is 0 at a sampled extremum; exact up to x = pi),
    cubic Hermite ``x^4 / 384`` (``h^4 max|f''''| / 384``, a bound for every h); beyond x = pi anything (2)."""
    x = np.asarray(x, dtype=float)
    e = x**4 / 384.0 if method == HERMITE else 1.0 - np.cos(np.minimum(x, np.pi) / 2.0)
    out = np.where(x > np.pi, 2.0, e)
    return float(out) if out.ndim == 0 else out


def resolvable_x(method: str, share: float) -> float:
    """The largest ``omega h`` whose sine error (:func:`sine_error`) is at most ``share`` of the amplitude."""
    if share >= (2.0 if method == HERMITE else 1.0) or share >= sine_error(method, np.pi):
        return math.pi
    if share <= 0.0:
        return 0.0
    return (384.0 * share) ** 0.25 if method == HERMITE else 2.0 * math.acos(1.0 - share)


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


@dataclass(frozen=True)
class _Peak:
    """A spectral component in one window that resampling cannot resolve."""

    omega_radps: float
    amplitude: float
    predicted: float
    step_s: float
    uniform: bool
    t0_s: float
    t1_s: float
    expected: bool = False
    beyond_nyquist: bool = False


def _window_starts(n: int, width: int, needed: np.ndarray) -> np.ndarray:
    """Starts of windows of ``width`` samples, half overlapping, that hold an interval with a grid time."""
    if n <= width:
        return np.array([0])
    starts = np.arange(0, n - width + 1, width // 2)
    if starts[-1] != n - width:
        starts = np.append(starts, n - width)
    csum = np.concatenate([[0], np.cumsum(needed)])
    held = csum[np.minimum(starts + width - 1, needed.size)] - csum[starts]
    return starts[held > 0]


def _trend(tau: np.ndarray) -> np.ndarray:
    """The cubic trend's basis in each window (Legendre polynomials of the window's time in [-1, 1]), (n, W, 4)."""
    x = 2.0 * tau / tau[:, -1:] - 1.0
    return np.stack([np.ones_like(x), x, 1.5 * x * x - 0.5, 2.5 * x**3 - 1.5 * x], axis=-1)


def _fit(X: np.ndarray, y: np.ndarray, wq: np.ndarray) -> np.ndarray:
    """Weighted least squares per window: the coefficients of the columns of ``X`` (n, W, m) fitting ``y``."""
    A = np.einsum("wki,wk,wkj->wij", X, wq, X)
    b = np.einsum("wki,wk,wk->wi", X, wq, y)
    try:
        return np.linalg.solve(A, b[..., None])[..., 0]
    except np.linalg.LinAlgError:  # a frequency the window cannot tell from its trend: fit one by one
        return np.stack([np.linalg.lstsq(A[i], b[i], rcond=None)[0] for i in range(A.shape[0])])


def _ls_amplitude(tau: np.ndarray, y: np.ndarray, wq: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Amplitude of the weighted least-squares fit of a cubic trend and ``a cos(omega tau) + b sin(omega tau)`` in
    each window (rows of ``tau``, ``y``, weights ``wq``) at that window's frequency ``omega``."""
    wave = np.stack([np.cos(omega[:, None] * tau), np.sin(omega[:, None] * tau)], axis=-1)
    coef = _fit(np.concatenate([_trend(tau), wave], axis=-1), y, wq)
    return np.hypot(coef[:, 4], coef[:, 5])


def _spectrum(
    tau: np.ndarray, z: np.ndarray, span: np.ndarray, uniform: np.ndarray, width: int
) -> tuple[np.ndarray, np.ndarray]:
    """``(omega, 2 |sum_k z_k exp(-i omega tau_k)|)`` per window (rows), OVERSAMPLE frequencies per cycle per window:
    by a zero-padded FFT on even steps, directly (a non-uniform DFT, bounded in memory) on uneven ones."""
    pad = OVERSAMPLE * width
    nf = pad // 2 + 1
    omega = np.empty((tau.shape[0], nf))
    amp = np.empty((tau.shape[0], nf))
    even = np.flatnonzero(uniform)
    if even.size:
        h = span[even] / (width - 1)
        omega[even] = 2.0 * np.pi * np.arange(nf)[None, :] / (pad * h[:, None])
        amp[even] = 2.0 * np.abs(np.fft.rfft(z[even], pad, axis=1))
    uneven = np.flatnonzero(~uniform)
    step = max(1, SCAN_CHUNK // (nf * width))
    for c0 in range(0, uneven.size, step):
        rows = uneven[c0 : c0 + step]
        omega[rows] = 2.0 * np.pi * (np.arange(nf) / OVERSAMPLE)[None, :] / span[rows, None]  # cycles per window
        phase = np.exp(-1j * omega[rows][:, :, None] * tau[rows][:, None, :])
        amp[rows] = 2.0 * np.abs(np.einsum("wfk,wk->wf", phase, z[rows]))
    return omega, amp


def unresolved(
    t: np.ndarray,
    y: np.ndarray,
    needed: np.ndarray,
    method: str,
    allowed: float,
    scale: float,
    expected_radps: Sequence[float] = (),
) -> _Peak | None:
    """The component of ``y`` the interpolant cannot resolve within ``allowed`` (the worst one), or None.

    Local spectra of windows of samples (Hann-weighted, trapezoid-weighted for uneven steps, a cubic trend removed)
    around the intervals holding grid times (``needed``, per interval); each window's components, strongest first
    (refined by a parabola in log amplitude, fitted by least squares and removed before the next scan), predict the
    error ``A sine_error(omega h)`` with h the largest step holding a grid time in the window. An expected frequency
    is fitted directly; beyond the window's Nyquist limit (``omega h >= pi``) it cannot be detected and is
    unresolved whenever a full-scale component would be.
    """
    if not needed.any() or allowed <= 0.0 or not (scale > 0.0):
        return None
    x_full = resolvable_x(method, allowed / scale)
    width = int(np.clip(math.ceil(WINDOW_PERIODS * 2.0 * math.pi / max(x_full, 1e-9)), MIN_WINDOW, MAX_WINDOW))
    width = min(width, t.size)
    starts = _window_starts(t.size, width, needed)
    # the samples' half range bounds a component's amplitude A from below by A cos(omega h / 2) (a crest lies within
    # h / 2 of a sample): a fitted amplitude above half range / cos(omega h / 2) is a window too short to tell a slow
    # component from the trend (a period many windows long), not content
    finite = y[np.isfinite(y)]
    bound = 0.5 * float(finite.max() - finite.min()) if finite.size else math.inf
    worst: _Peak | None = None
    rank: tuple[bool, float, float] = (False, 0.0, 0.0)
    per_chunk = max(1, WINDOW_CHUNK // width)  # windows analysed at once: memory bounded whatever the export's size
    for c0 in range(0, starts.size, per_chunk):
        peak = _unresolved_in(
            t, y, needed, starts[c0 : c0 + per_chunk], width, method, allowed, scale, expected_radps, bound
        )
        if peak is not None and _rank(peak) > rank:
            worst, rank = peak, _rank(peak)
    return worst


def _rank(peak: _Peak) -> tuple[bool, float, float]:
    """Which unresolved component to report: an undetectable expected one first, then the strongest (its frequency
    is the best estimated: a window that holds a coarse stretch only at its edge sees it in few cycles)."""
    return (peak.beyond_nyquist, 0.0 if peak.beyond_nyquist else peak.amplitude, peak.predicted)


def _unresolved_in(
    t: np.ndarray,
    y: np.ndarray,
    needed: np.ndarray,
    starts: np.ndarray,
    width: int,
    method: str,
    allowed: float,
    scale: float,
    expected_radps: Sequence[float],
    bound: float = math.inf,
) -> _Peak | None:
    """:func:`unresolved` for the windows that start at ``starts``; ``bound``: half the channel's range (a
    component sampled at steps h has an amplitude of at most ``bound / cos(omega h / 2)``)."""
    idx = starts[:, None] + np.arange(width)[None, :]
    tw, yw = t[idx], y[idx]
    dt = np.diff(tw, axis=1)
    need_w = needed[idx[:, :-1]]
    h_loc = np.where(need_w, dt, 0.0).max(axis=1)
    h_med = np.median(dt, axis=1)
    uniform = dt.max(axis=1) <= dt.min(axis=1) * (1.0 + 1e-6)
    tau = tw - tw[:, :1]
    span = tau[:, -1]
    hann = 0.5 - 0.5 * np.cos(2.0 * np.pi * tau / span[:, None])
    q = np.zeros_like(tau)
    q[:, :-1] += 0.5 * dt
    q[:, 1:] += 0.5 * dt
    wq = hann * q
    # weighted cubic detrend: what is left oscillates (a trend's leftover curvature leaks little through Hann)
    sw = wq.sum(axis=1)
    basis = _trend(tau)
    resid = yw - np.einsum("wkj,wj->wk", basis, _fit(basis, yw, wq))
    worst: _Peak | None = None

    def consider(peak: _Peak) -> None:
        nonlocal worst
        if peak.predicted > allowed and (worst is None or _rank(peak) > _rank(worst)):
            worst = peak

    # expected frequencies: fitted at that frequency in every window
    for omega in expected_radps:
        x = omega * h_loc
        amp = np.minimum(_ls_amplitude(tau, yw, wq, np.full(tau.shape[0], omega)), _amplitude_cap(bound, x))
        for i in range(tau.shape[0]):
            if x[i] >= np.pi:  # undetectable: unresolved when a full-scale component would be
                predicted, a, beyond = scale * sine_error(method, x[i]), math.nan, True
            else:
                predicted, a, beyond = amp[i] * sine_error(method, x[i]), amp[i], False
            consider(_Peak(omega, a, predicted, h_loc[i], bool(uniform[i]), tw[i, 0], tw[i, -1], True, beyond))
    # detected content, strongest first: each window's strongest peak is refined (a parabola in log amplitude),
    # fitted by least squares with the trend and subtracted, and the window scanned again (prewhitening), so that
    # the leakage of a strong resolved component (the sidelobes of uneven steps) is never taken for content
    strongest: dict[int, _Peak] = {}
    active = np.arange(tau.shape[0])
    for _ in range(MAX_COMPONENTS):
        if active.size == 0:
            break
        omega, amp = _spectrum(tau[active], wq[active] * resid[active], span[active], uniform[active], width)
        amp = amp / sw[active, None]
        band = (omega >= 4.0 * np.pi / span[active, None]) & (omega <= np.pi / h_med[active, None])
        amp = np.where(band, amp, 0.0)
        pred = amp * sine_error(method, omega * h_loc[active, None])
        keep = pred.max(axis=1) > 0.5 * allowed  # something left that could matter (a bin's amplitude is a bit low)
        active, omega, amp = active[keep], omega[keep], amp[keep]
        if active.size == 0:
            break
        k = np.clip(np.argmax(amp, axis=1), 1, amp.shape[1] - 2)
        r = np.arange(active.size)
        la, lb, lc = (np.log(np.maximum(amp[r, k + d], 1e-300)) for d in (-1, 0, 1))
        den = la - 2.0 * lb + lc
        shift = np.where(den < 0, np.clip(0.5 * (la - lc) / np.where(den < 0, den, -1.0), -0.5, 0.5), 0.0)
        w_peak = omega[r, k] + shift * (omega[r, k + 1] - omega[r, k])
        wave = np.stack([np.cos(w_peak[:, None] * tau[active]), np.sin(w_peak[:, None] * tau[active])], axis=-1)
        X = np.concatenate([_trend(tau[active]), wave], axis=-1)
        coef = _fit(X, resid[active], wq[active])
        resid[active] -= np.einsum("wkj,wj->wk", X, coef)
        x = w_peak * h_loc[active]
        a = np.minimum(np.hypot(coef[:, 4], coef[:, 5]), _amplitude_cap(bound, x))
        for n, i in enumerate(active):
            peak = _Peak(
                float(w_peak[n]), float(a[n]), float(a[n] * sine_error(method, x[n])), float(h_loc[i]),
                bool(uniform[i]), float(tw[i, 0]), float(tw[i, -1]),
            )  # fmt: skip
            # per window the strongest unresolved component: on uneven steps an alias may fit a coarse stretch as
            # well as the true frequency, but not the finer samples around it, so it comes out weaker
            if peak.predicted > allowed and (i not in strongest or peak.amplitude > strongest[i].amplitude):
                strongest[i] = peak
    for peak in strongest.values():
        consider(peak)
    return worst


def _amplitude_cap(half_range: float, x: np.ndarray) -> np.ndarray:
    """The largest amplitude of a component at ``x = omega h`` in a channel of this half range (beyond x = pi no
    cap: the component may fall between samples)."""
    c = np.cos(np.minimum(np.asarray(x, dtype=float), np.pi) / 2.0)
    return np.where(c > 1e-3, half_range / np.maximum(c, 1e-3), np.inf)


def _coarse_message(name: str, peak: _Peak, method: str, allowed: float, scale: float, where: str) -> str:
    steps = f"every {peak.step_s:.3g} s" if peak.uniform else f"with steps up to {peak.step_s:.3g} s"
    head = (
        f"{_prefix(where)}{name} sampled {steps} (t = {peak.t0_s:.6g} to {peak.t1_s:.6g} s) cannot resolve "
        f"{peak.omega_radps:.3g} rad/s"
    )
    if peak.beyond_nyquist:
        x = resolvable_x(method, allowed / scale)
        return (
            f"{head} (the frequency expected of it): {peak.omega_radps:.3g} rad/s times the step is beyond pi, so "
            f"content there cannot be seen in the samples; {method} resolves it to {allowed / scale:.2%} of the "
            f"channel's scale with steps of at most {x / peak.omega_radps:.3g} s ({2 * math.pi / x:.0f} samples per "
            f"period)"
        )
    x = resolvable_x(method, allowed / peak.amplitude)
    what = "the frequency expected of it" if peak.expected else "found in its samples"
    return (
        f"{head} ({what}, amplitude {peak.amplitude:.3g}, {peak.amplitude / scale:.0%} of the channel's scale "
        f"{scale:.3g}): {method}'s error there would reach {peak.predicted:.3g}, more than the {allowed:.3g} "
        f"resampling may add; steps of at most {x / peak.omega_radps:.3g} s are needed ({2 * math.pi / x:.0f} "
        f"samples per period)"
    )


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
            raise ResamplingError(_coarse_message(name, peak, method, limit, scale, where))
        primary, estimate = _interpolate(method, t, y_use, dy, tq)
        if wrapped:  # back into (-pi, pi], touching only what left it
            out_of = (primary > np.pi) | (primary <= -np.pi)
            primary[out_of] = np.pi - np.mod(np.pi - primary[out_of], 2.0 * np.pi)
        out = np.empty(grid.size)
        out[~off] = y[match[~off]]
        out[off] = primary
        values[name], errors[name], methods[name], scales[name] = out, float(estimate.max()), method, scale
    return Resampled(values, errors, methods, max_step, scales)
