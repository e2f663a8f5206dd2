"""Distance metrics between two aligned trajectories, per channel, inside the comparison window.

Definitions (``docs/comparisons.md``): with e = b - a on the window,

* ``max_abs`` = max |e|, ``rms`` = sqrt(mean e^2), in the channel's unit;
* ``normalized`` = max_abs / scale, scale = the channel's peak |a| (for H: the peak |H| vector),
  floored per channel kind so that near-zero channels do not blow up;
* ``peak_rel`` = |peak |b| - peak |a|| / scale: do the models reach the same amplitude (insensitive to
  a phase drift, which ``normalized`` is not);
* ``frequency_a/b`` dominant angular frequency (rad/s) of each model's signal, ``frequency_rel`` =
  |w_b - w_a| / w_a, and ``phase_rad`` = phase lead of b over a at w_a (positive: b ahead), for
  oscillatory channels only (NaN otherwise).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from comparisons.core.align import Aligned
from scenarios import trajectory as schema

#: below this the system's angular momentum counts as zero (these spacecraft carry 1-20 N m s)
H_SCALE_FLOOR_NMS = 1e-4
#: scale floors per kind of channel (``scenarios.trajectory.column_kind``, in the channel's unit): below these a
#: channel counts as "at rest". Angles 1e-3 rad (0.06 deg); body rates 1e-6 rad/s (0.2 % of the orbital rate at
#: 6000 km, 4.6e-4 rad/s); tips 1e-4 m; deployed lengths 1 m (prescribed: judged by max_abs); H in N m s
SCALE_FLOORS = {"angle": 1e-3, "rate": 1e-6, "tip deflection": 1e-4, "length": 1.0,
                "angular momentum": H_SCALE_FLOOR_NMS}  # fmt: skip


@dataclass
class ChannelMetrics:
    channel: str
    max_abs: float
    rms: float
    scale: float
    normalized: float
    peak_a: float
    peak_b: float
    peak_rel: float
    frequency_a: float
    frequency_b: float
    frequency_rel: float
    phase_rad: float
    oscillatory: bool

    def as_dict(self) -> dict:
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}


def scale_floor(channel: str) -> float:
    """The scale floor of a channel, by its kind in the trajectory schema (0 for a channel the schema lacks)."""
    return SCALE_FLOORS.get(schema.column_kind(channel), 0.0)


def dominant_frequency(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Dominant angular frequency (rad/s) and the fraction of the signal's variance it carries.

    The signal is detrended (linear), Hann-windowed and zero-padded; the peak is refined by a parabola
    through the log spectrum. A peak needs at least two periods in the record to count.
    """
    n = y.size
    if n < 8:
        return math.nan, 0.0
    dt = float(t[1] - t[0])
    x = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    var = float(np.mean(x * x))
    if var <= 0.0 or not math.isfinite(var):
        return math.nan, 0.0
    pad = 8 * n
    spec = np.abs(np.fft.rfft(x * np.hanning(n), pad)) ** 2
    k = int(np.argmax(spec[1:])) + 1
    if 0 < k < spec.size - 1:
        la, lb, lc = np.log(spec[k - 1 : k + 2] + 1e-300)
        shift = 0.5 * (la - lc) / (la - 2 * lb + lc) if (la - 2 * lb + lc) != 0 else 0.0
    else:
        shift = 0.0
    w = 2.0 * np.pi * (k + shift) / (pad * dt)
    duration = float(t[-1] - t[0])
    if w * duration < 2 * 2 * np.pi:
        return math.nan, 0.0
    # share of variance at that frequency: least-squares sinusoid fit
    c, s = np.cos(w * t), np.sin(w * t)
    X = np.column_stack((c, s, np.ones_like(t)))
    coef, *_ = np.linalg.lstsq(X, x, rcond=None)
    fitted = X @ coef
    return float(w), float(np.mean(fitted * fitted) / var)


def phase_at(t: np.ndarray, y: np.ndarray, w: float) -> float:
    """Phase (rad) of the component of y at angular frequency w, as in y ~ A cos(w t + phase)."""
    X = np.column_stack((np.cos(w * t), np.sin(w * t), np.ones_like(t), t - t[0]))
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    return float(math.atan2(-coef[1], coef[0]))


def channel_metrics(aligned: Aligned, channel: str) -> ChannelMetrics:
    m = aligned.window
    t = aligned.t_s[m]
    a = aligned.a[channel].to_numpy()[m]
    b = aligned.b[channel].to_numpy()[m]
    e = aligned.errors[channel].to_numpy()[m]
    max_abs = float(np.max(np.abs(e))) if e.size else math.nan
    rms = float(np.sqrt(np.mean(e * e))) if e.size else math.nan
    if schema.column_kind(channel) == "angular momentum":  # each component against the peak |H| vector
        H = np.column_stack([aligned.a[f"H_{c}_Nms"].to_numpy()[m] for c in "xyz"])
        scale = max(float(np.max(np.linalg.norm(H, axis=1))), scale_floor(channel))
    else:
        scale = max(float(np.max(np.abs(a))), scale_floor(channel))
    if not math.isfinite(scale):
        scale = math.nan  # max() may have dropped a NaN peak in favour of the floor
    normalized = max_abs / scale if scale > 0 else math.nan
    peak_a = float(np.max(np.abs(a))) if a.size else math.nan
    peak_b = float(np.max(np.abs(b))) if b.size else math.nan
    finite = bool(np.all(np.isfinite(a)) and np.all(np.isfinite(b)))
    # a non-finite sample poisons every metric (the verdict fails it); no spectrum of garbage
    wa, share_a = dominant_frequency(t, a) if finite else (math.nan, 0.0)
    wb, share_b = dominant_frequency(t, b) if finite else (math.nan, 0.0)
    oscillatory = (
        math.isfinite(wa) and math.isfinite(wb) and min(share_a, share_b) > 0.2 and scale > scale_floor(channel)
    )
    if oscillatory:
        f_rel = abs(wb - wa) / wa
        d = phase_at(t, b, wa) - phase_at(t, a, wa)
        phase = float(np.pi - np.mod(np.pi - d, 2 * np.pi))
    else:
        f_rel = phase = math.nan
    return ChannelMetrics(
        channel=channel,
        max_abs=max_abs,
        rms=rms,
        scale=scale,
        normalized=normalized,
        peak_a=peak_a,
        peak_b=peak_b,
        peak_rel=abs(peak_b - peak_a) / scale if scale > 0 else math.nan,
        frequency_a=wa if oscillatory else math.nan,
        frequency_b=wb if oscillatory else math.nan,
        frequency_rel=f_rel,
        phase_rad=phase,
        oscillatory=bool(oscillatory),
    )


def all_metrics(aligned: Aligned) -> dict[str, ChannelMetrics]:
    return {c: channel_metrics(aligned, c) for c in aligned.channels}
