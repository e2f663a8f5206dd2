"""Whether an export's samples resolve a channel's frequency content (``docs/external/resampling.md``, "Too coarse"):
local spectra of windows of samples around the grid times, each component's predicted interpolation error
``A sine_error(omega h)`` against what resampling may add; the worst unresolved component and its message."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: the interpolants (their names, as the evidence shows them)
HERMITE = "cubic Hermite"  # values and the derivative given (scipy CubicHermiteSpline)
PCHIP = "PCHIP"  # values only (scipy PchipInterpolator)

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


@dataclass(frozen=True)
class Peak:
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
) -> Peak | None:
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
    worst: Peak | None = None
    rank: tuple[bool, float, float] = (False, 0.0, 0.0)
    per_chunk = max(1, WINDOW_CHUNK // width)  # windows analysed at once: memory bounded whatever the export's size
    for c0 in range(0, starts.size, per_chunk):
        peak = _unresolved_in(
            t, y, needed, starts[c0 : c0 + per_chunk], width, method, allowed, scale, expected_radps, bound
        )
        if peak is not None and _rank(peak) > rank:
            worst, rank = peak, _rank(peak)
    return worst


def _rank(peak: Peak) -> tuple[bool, float, float]:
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
) -> Peak | None:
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
    worst: Peak | None = None

    def consider(peak: Peak) -> None:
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
            consider(Peak(omega, a, predicted, h_loc[i], bool(uniform[i]), tw[i, 0], tw[i, -1], True, beyond))
    # detected content, strongest first: each window's strongest peak is refined (a parabola in log amplitude),
    # fitted by least squares with the trend and subtracted, and the window scanned again (prewhitening), so that
    # the leakage of a strong resolved component (the sidelobes of uneven steps) is never taken for content
    strongest: dict[int, Peak] = {}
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
            peak = Peak(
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


def coarse_message(name: str, peak: Peak, method: str, allowed: float, scale: float, where: str) -> str:
    steps = f"every {peak.step_s:.3g} s" if peak.uniform else f"with steps up to {peak.step_s:.3g} s"
    prefix = f"{where}: " if where else ""
    head = (
        f"{prefix}{name} sampled {steps} (t = {peak.t0_s:.6g} to {peak.t1_s:.6g} s) cannot resolve "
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
