"""Resampling an export onto the scenario's grid (``comparisons/external/resample.py``,
``docs/external/resampling.md``): exactness on the grid, the interpolants' convergence orders, the error estimate
against closed-form truths, every refusal by its message, the coarse-sampling criterion at its threshold, and the
time offset / epoch helpers.

The truths are closed forms (sines, a decaying oscillation, a ramp then hold) or scipy's own interpolants; the
interpolation errors measured here are far above round-off (>= 1e-9 of the amplitude), so tolerances are about the
asymptotic regime of each claim, stated per test.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicHermiteSpline, CubicSpline, PchipInterpolator

import scenarios
from comparisons.core.errors import InputError
from comparisons.external.resample import (
    GRID_SAMPLES,
    HERMITE,
    KINK_GUARD,
    ON_GRID,
    PCHIP,
    ResamplingError,
    default_allowed_error,
    grid_tolerance_s,
    kink_guard,
    quintic_hermite,
    resample,
)
from comparisons.external.resolution import resolvable_x, sine_error

#: an allowance no channel exceeds: the coarse-sampling criterion off, for the convergence studies past it
UNLIMITED = 1e9


def slope(h: np.ndarray, e: np.ndarray) -> float:
    """Least-squares slope of log e against log h: the convergence order."""
    return float(np.polyfit(np.log(h), np.log(e), 1)[0])


# --- the error model the criterion rests on ------------------------------------------------------------------------


@pytest.mark.parametrize("x", [0.05, 0.2, 0.5, 1.0, 2.0, 3.0])
def test_sine_error_is_the_worst_error_of_scipys_interpolants(x):
    """``sine_error`` is the largest error over phase and position of scipy's PCHIP (exactly 1 - cos(x/2): the
    flattened peak) and bounds scipy's cubic Hermite (x^4/384, approached for small x). Evaluated at 4000 points
    per interval around a peak placed at 20 positions between two samples: the max found is within 0.3 % of the
    supremum (PCHIP's worst case is the peak midway between samples, which the set holds)."""
    t = np.arange(0.0, 40.0)
    tf = np.linspace(17.0, 23.0, 24001)
    e_p = e_h = 0.0
    for delta in np.linspace(0.0, 1.0, 20, endpoint=False):  # a peak at 20 + delta: every position between samples
        w = x  # h = 1
        y, yf = np.cos(w * (t - 20.0 - delta)), np.cos(w * (tf - 20.0 - delta))
        e_p = max(e_p, float(np.max(np.abs(PchipInterpolator(t, y)(tf) - yf))))
        e_h = max(e_h, float(np.max(np.abs(CubicHermiteSpline(t, y, -w * np.sin(w * (t - 20.0 - delta)))(tf) - yf))))
    assert e_p == pytest.approx(sine_error(PCHIP, x), rel=3e-3)
    assert e_h <= sine_error(HERMITE, x) * (1 + 1e-9)
    if x <= 0.5:
        assert e_h >= 0.99 * sine_error(HERMITE, x)


def test_resolvable_x_inverts_the_sine_error():
    """``resolvable_x(share)`` is the largest omega h with ``sine_error <= share`` (to round-off), capped at pi."""
    for method in (PCHIP, HERMITE):
        for share in (1e-4, 1e-3, 5e-3, 1e-2, 0.1):
            x = resolvable_x(method, share)
            assert sine_error(method, x) == pytest.approx(share, rel=1e-9)
        assert resolvable_x(method, 5.0) == math.pi


def test_default_allowances_are_a_tenth_of_the_default_limits():
    """A tenth of ``scenarios.criteria.DEFAULT_LIMITS``: angles and rates 5 % normalized, tips 10 %, H 1 % (and a
    channel no default names), lengths 1 mm absolute."""
    assert default_allowed_error("pitch_rad", 2.0) == pytest.approx(0.1 * 0.05 * 2.0)
    assert default_allowed_error("omega_x_radps", 1e-3) == pytest.approx(0.1 * 0.05 * 1e-3)
    assert default_allowed_error("boom3_tip_w_m", 0.2) == pytest.approx(0.1 * 0.10 * 0.2)
    assert default_allowed_error("H_z_Nms", 10.0) == pytest.approx(0.1 * 0.01 * 10.0)
    assert default_allowed_error("boom1_length_m", 100.0) == pytest.approx(1e-4)
    assert default_allowed_error("their_extra", 3.0) == pytest.approx(0.1 * 0.01 * 3.0)


def test_quintic_hermite_is_scipys_bpoly_from_derivatives():
    """The secondary interpolant of Hermite channels (values, first and second derivatives) equals scipy's
    ``BPoly.from_derivatives`` (an independent implementation) to round-off, on uneven steps."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.2, 1.5, 30))
    y, dy, ddy = rng.normal(size=(3, t.size))
    tq = np.linspace(t[0], t[-1], 777)
    ref = BPoly.from_derivatives(t, np.column_stack([y, dy, ddy]))(tq)
    assert np.max(np.abs(quintic_hermite(t, y, dy, ddy, tq) - ref)) < 1e-11 * np.max(np.abs(ref))


def test_kink_guard_bounds_pchip_at_a_slope_kink():
    """At a slope jump ds between samples (unit steps), PCHIP's largest error is at most 1/3 of the largest
    |fourth difference| around it, whatever the kink's position (the bound is reached at some position), so
    KINK_GUARD = 1/2 bounds it with a margin of 1.5. 200 kink positions in a step, PCHIP evaluated every 5e-4."""
    ratios = []
    k = np.arange(-10.0, 11.0)
    tf = np.linspace(-5.0, 5.0, 20001)
    for theta in np.linspace(0.0, 1.0, 200, endpoint=False):
        y = np.maximum(k - theta, 0.0)
        err = np.max(np.abs(PchipInterpolator(k, y)(tf) - np.maximum(tf - theta, 0.0)))
        ratios.append(err / np.max(np.abs(np.diff(y, 4))))
        j = int(np.searchsorted(k, theta, side="right")) - 1  # the kink's interval
        assert kink_guard(k, y)[j] == pytest.approx(np.max(np.abs(np.diff(y, 4))[max(j - 3, 0) : j + 1]))
    assert max(ratios) == pytest.approx(1.0 / 3.0, rel=1e-6)
    assert KINK_GUARD / max(ratios) >= 1.5 - 1e-9


# --- convergence orders --------------------------------------------------------------------------------------------

SIGNALS = {
    "sines": (
        lambda t: np.sin(0.3 * t) + 0.5 * np.sin(0.71 * t + 1.0) + 0.2 * np.cos(1.3 * t),
        lambda t: 0.3 * np.cos(0.3 * t) + 0.355 * np.cos(0.71 * t + 1.0) - 0.26 * np.sin(1.3 * t),
    ),
    "decaying": (
        lambda t: np.exp(-0.05 * t) * np.sin(0.8 * t),
        lambda t: np.exp(-0.05 * t) * (0.8 * np.cos(0.8 * t) - 0.05 * np.sin(0.8 * t)),
    ),
}
STEPS = np.array([0.4, 0.28, 0.2, 0.14, 0.1, 0.07, 0.0495])  # omega h from 0.52 down to 0.015
DENSE_GRID = np.arange(0.0, 60.0001, 0.05)


def _convergence(name: str) -> dict[str, np.ndarray]:
    """Per step, the worst error on the dense grid over 8 offsets of the samples (the sup over where the samples fall
    relative to the peaks, which decides PCHIP's flattening): primaries, their estimates, and the secondaries."""
    f, df = SIGNALS[name]
    monotone = np.abs(df(DENSE_GRID)) > 0.3 * np.abs(df(DENSE_GRID)).max()  # away from every extremum
    keys = ("hermite", "hermite_estimate", "pchip", "pchip_estimate", "pchip_monotone", "spline", "quintic")
    out: dict[str, list[float]] = {k: [] for k in keys}
    for h in STEPS:
        worst = dict.fromkeys(keys, 0.0)
        for offset in np.arange(8) / 8.0:
            t = np.arange(-(offset + 0.01) * h, 61.0, h)  # no sample on a grid time
            y, dy = f(t), df(t)
            for key, der in (("hermite", {"c": dy}), ("pchip", None)):
                r = resample(t, {"c": y}, DENSE_GRID, derivatives=der, allowed={"c": UNLIMITED})
                err = np.abs(r.values["c"] - f(DENSE_GRID))
                worst[key] = max(worst[key], err.max())
                worst[key + "_estimate"] = max(worst[key + "_estimate"], r.error_estimate["c"])
                if key == "pchip":
                    worst["pchip_monotone"] = max(worst["pchip_monotone"], err[monotone].max())
            spline = CubicSpline(t, y)(DENSE_GRID)
            quintic = quintic_hermite(t, y, dy, CubicSpline(t, dy)(t, 1), DENSE_GRID)
            worst["spline"] = max(worst["spline"], np.max(np.abs(spline - f(DENSE_GRID))))
            worst["quintic"] = max(worst["quintic"], np.max(np.abs(quintic - f(DENSE_GRID))))
        for key in keys:
            out[key].append(worst[key])
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("name", sorted(SIGNALS))
def test_convergence_orders_of_the_interpolants(name):
    """Fitted slopes of log max error vs log step over omega h = 0.015 .. 0.5 (an 8x range of steps, the worst of 8
    sample offsets each). Primaries: cubic Hermite 4 (its error h^4 f''''/384; fitted 4.000 .. 4.001, tolerance
    0.1); PCHIP 2 in the max norm (the flattened peaks, 1 - cos(x/2) = x^2/8 - x^4/384; fitted 2.04 .. 2.14, the
    decaying signal's largest peak weighing more at coarse steps: tolerance 0.25) and 3 where the signal is
    monotone (|f'| > 0.3 max: its harmonic-mean slopes are O(h^2); fitted 3.14 .. 3.22, tolerance 0.3). The
    estimates converge at their primary's order (same tolerances). Secondaries, an order or more better, which
    makes their difference from the primary an estimate of its error: the not-a-knot spline 4 (fitted 3.99 ..
    4.33, the end conditions' pre-asymptotic share: tolerance 0.4), the quintic Hermite with second derivatives
    from the not-a-knot spline of the derivative samples at least 5 (6.4 inside, where the spline's knot
    derivatives are superconvergent, O(h^4); 5.0 where the ends dominate, where they are O(h^3))."""
    c = _convergence(name)
    assert slope(STEPS, c["hermite"]) == pytest.approx(4.0, abs=0.1)
    assert slope(STEPS, c["hermite_estimate"]) == pytest.approx(4.0, abs=0.1)
    assert slope(STEPS, c["pchip"]) == pytest.approx(2.0, abs=0.25)
    assert slope(STEPS, c["pchip_estimate"]) == pytest.approx(2.0, abs=0.25)
    assert slope(STEPS, c["pchip_monotone"]) == pytest.approx(3.0, abs=0.3)
    assert slope(STEPS, c["spline"]) == pytest.approx(4.0, abs=0.4)
    assert slope(STEPS, c["quintic"]) >= 4.8


# --- the estimate against the truth --------------------------------------------------------------------------------


def _scenario_like(f, df, h: float, hermite: bool, grid: np.ndarray, **kw):
    t = np.arange(grid[0] - 0.37 * h, grid[-1] + h, h)  # another epoch: no sample on a grid time
    return resample(t, {"c": f(t)}, grid, derivatives={"c": df(t)} if hermite else None, **kw)


@pytest.mark.parametrize("hermite", [False, True], ids=["pchip", "hermite"])
@pytest.mark.parametrize("name", ["sines", "decaying", "slow_sines"])
@pytest.mark.parametrize("fraction", [0.2, 0.5, 0.95])
def test_error_estimate_tracks_the_true_error_on_smooth_signals(name, hermite, fraction):
    """On smooth signals, at steps the criterion accepts (a fraction 0.2 .. 0.95 of the largest accepted step of
    their fastest component, tips' 1 % allowance), the estimate is the true max error on the grid within 2 % for
    PCHIP (vs the not-a-knot spline, whose error is O(x^2) of PCHIP's: measured <= 0.3 %) and 15 % for cubic
    Hermite (vs the quintic, whose error relative to Hermite's also grows as x^2: measured 9 % at 0.95 of the
    accepted x = 1.4, i.e. 4.7 samples per period). Grid 0.5 s (20 s for the slow signals), samples offset from it."""
    slow = name == "slow_sines"
    f, df = SIGNALS["sines" if slow else name]
    if slow:  # the same sum 100 times slower on a 20 s grid: the scenario's kind of export
        f, df = (lambda t, g=f: g(t / 100.0)), (lambda t, g=df: g(t / 100.0) / 100.0)
    fastest = (1.3 / 100.0) if slow else (1.3 if name == "sines" else 0.8)
    grid = np.arange(0.0, 6000.0001, 20.0) if slow else np.arange(0.0, 60.0001, 0.5)
    method = HERMITE if hermite else PCHIP
    allowed = 1e-2  # the amplitude is ~1, the share a tip has
    h = fraction * resolvable_x(method, allowed) / fastest
    r = _scenario_like(f, df, h, hermite, grid, allowed={"c": allowed})
    true = np.max(np.abs(r.values["c"] - f(grid)))
    assert r.method["c"] == method
    assert true > 1e-9  # far above round-off: the ratio is about interpolation
    assert r.error_estimate["c"] == pytest.approx(true, rel=0.15 if hermite else 0.02)


def test_error_estimate_bounds_pchip_at_the_kink_of_a_ramp_then_hold():
    """A deployment-like length profile (0.05 m/s to an arbitrary time, then held), 60 random kink positions and
    steps 0.5 .. 8 s, samples offset from a 20 s grid: the estimate is never below the true error on the grid (the
    fourth-difference guard; the spline alone may be 8x low, the kink being first order for every C1 cubic) and
    at most the guard's ceiling, the slope jump times the step (1/2 of max |Delta^4 y| <= 2 ds h) plus the
    spline's ringing."""
    rng = np.random.default_rng(7)
    grid = np.arange(0.0, 1000.0001, 20.0)
    lows = []
    for _ in range(60):
        h, tk = rng.uniform(0.5, 8.0), rng.uniform(300.0, 700.0)
        t = np.arange(-rng.uniform(0.0, h), 1000.0 + h, h)

        def f(s, tk=tk):
            return np.minimum(0.05 * s, 0.05 * tk)

        r = resample(t, {"boom1_length_m": f(t)}, grid, allowed={"boom1_length_m": UNLIMITED})
        true = np.max(np.abs(r.values["boom1_length_m"] - f(grid)))
        est = r.error_estimate["boom1_length_m"]
        assert est >= true
        assert est <= 2.0 * 0.05 * h
        spline = CubicSpline(t, f(t))(grid)
        lows.append(np.max(np.abs(PchipInterpolator(t, f(t))(grid) - spline)) / max(true, 1e-300))
    assert min(lows) < 0.5  # without the guard the estimate would have been low


def test_variable_steps_of_an_rk45_run_of_a_damped_oscillator():
    """The times of scipy's RK45 on x'' + 2 zeta w x' + w^2 x = 0 (its own steps, uneven), x by cubic Hermite with
    its derivative v (the state), v by PCHIP, onto a 1 s grid: accepted, and each estimate is the true error
    (against the closed form) within 10 % plus twice the solver's own error at the samples (rtol 1e-9: ~2e-9,
    a tenth of Hermite's ~2e-8 and far below PCHIP's ~1e-5)."""
    from scipy.integrate import solve_ivp

    w, zeta = 0.6, 0.02
    wd = w * math.sqrt(1 - zeta**2)

    def x_of(t):
        return np.exp(-zeta * w * t) * np.cos(wd * t)

    def v_of(t):
        return np.exp(-zeta * w * t) * (-zeta * w * np.cos(wd * t) - wd * np.sin(wd * t))

    sol = solve_ivp(
        lambda t, s: [s[1], -2 * zeta * w * s[1] - w * w * s[0]], (0.0, 200.0), [1.0, -zeta * w], rtol=1e-9,
        atol=1e-11, method="RK45",
    )  # fmt: skip
    t, (x, v) = sol.t, sol.y
    steps = np.diff(t)
    assert steps.max() > 10 * steps.min()  # really uneven
    solver = max(np.max(np.abs(x - x_of(t))), np.max(np.abs(v - v_of(t))))
    grid = np.arange(0.0, 200.0001, 1.0)
    r = resample(t, {"roll_rad": x, "omega_x_radps": v}, grid, derivatives={"roll_rad": v})
    assert r.method == {"roll_rad": HERMITE, "omega_x_radps": PCHIP}
    for name, truth in (("roll_rad", x_of), ("omega_x_radps", v_of)):
        true = np.max(np.abs(r.values[name] - truth(grid)))
        assert true > 5 * solver
        assert abs(r.error_estimate[name] - true) <= 0.1 * true + 2 * solver
    assert r.values["roll_rad"][0] == x[0]  # t = 0 is a sample: taken as it is


def test_angles_are_interpolated_unwrapped_and_wrapped_back():
    """A roll spinning at 0.5 rad/s, exported wrapped to (-pi, pi] every 0.25 s: interpolated across the wraps
    (unwrapped), then wrapped back; equal to the wrapped truth to the interpolant's error (PCHIP is exact on the
    linear angle; 1e-12)."""
    t = np.arange(-0.1, 60.0, 0.25)
    wrap = lambda a: np.pi - np.mod(np.pi - a, 2 * np.pi)  # noqa: E731
    grid = np.arange(0.0, 50.0001, 2.0)
    r = resample(t, {"roll_rad": wrap(0.5 * t)}, grid)
    assert np.all((r.values["roll_rad"] > -np.pi) & (r.values["roll_rad"] <= np.pi))
    d = np.abs(r.values["roll_rad"] - wrap(0.5 * grid))
    assert np.max(np.minimum(d, 2 * np.pi - d)) < 1e-12
    assert r.error_estimate["roll_rad"] < 1e-12


# --- exactness -----------------------------------------------------------------------------------------------------


def test_an_export_on_the_grid_is_returned_bit_for_bit():
    """Times within the reader's tolerance of the grid: values unchanged (bit for bit, a NaN included: the verdict
    treats it as it always has), error 0, method "on grid"; so existing on-grid exports get identical verdicts."""
    sc = scenarios.load("gg_pitch_impulse_fixed_rigid", ["output.duration_orbits=0.3"])
    grid = sc.times_s()
    tol = grid_tolerance_s(grid)
    assert tol == 1e-9 * max(1.0, float(grid[-1])) + 1e-6 * sc.output.step_s  # read.py's formula
    rng = np.random.default_rng(0)
    t = grid + rng.uniform(-0.9, 0.9, grid.size) * tol
    y = rng.normal(size=grid.size)
    y[5] = np.nan
    r = resample(t, {"pitch_rad": y, "boom1_tip_v_m": 1e-3 * y}, grid)
    assert r.method == {"pitch_rad": ON_GRID, "boom1_tip_v_m": ON_GRID}
    assert r.error_estimate == {"pitch_rad": 0.0, "boom1_tip_v_m": 0.0}
    assert r.values["pitch_rad"].tobytes() == y.tobytes()
    assert r.values["boom1_tip_v_m"].tobytes() == (1e-3 * y).tobytes()
    assert r.values["pitch_rad"] is not y  # a copy: the caller's array is not shared


def test_an_export_holding_every_grid_time_gives_those_samples():
    """A 0.1 s log for a 20 s grid (times summed step by step, off the grid by round-off): the samples at the grid
    times, bit for bit, error 0, "grid samples", however coarse the grid is for the content (nothing is
    interpolated)."""
    grid = np.arange(0.0, 2000.0001, 20.0)
    t = np.concatenate([[0.0], np.cumsum(np.full(20000, 0.1))])  # a logger adding its step: round-off drifts
    assert not np.array_equal(t[::200], grid) and np.max(np.abs(t[::200] - grid)) < grid_tolerance_s(grid)
    y = np.sin(0.65 * t)
    r = resample(t, {"boom1_tip_v_m": y}, grid)
    assert r.method["boom1_tip_v_m"] == GRID_SAMPLES and r.error_estimate["boom1_tip_v_m"] == 0.0
    assert r.values["boom1_tip_v_m"].tobytes() == y[::200].tobytes()


def test_grid_times_among_samples_are_taken_exactly_the_others_interpolated():
    """An export that holds some grid times (a 3 s log for a 2 s grid): those are its samples bit for bit, the
    rest interpolated; the estimate is over the interpolated ones."""
    grid = np.arange(0.0, 60.0001, 2.0)
    t = np.arange(0.0, 61.0, 3.0)
    y = np.sin(0.05 * t)
    r = resample(t, {"pitch_rad": y}, grid)
    on = np.isin(grid, t)
    assert r.values["pitch_rad"][on].tobytes() == y[np.isin(t, grid)].tobytes()
    assert r.method["pitch_rad"] == PCHIP and r.error_estimate["pitch_rad"] > 0


def test_constants_and_ramps_are_reproduced():
    """A constant channel (a map's value) and a linear one are reproduced by PCHIP to round-off with estimate
    ~0 (every cubic is exact on them)."""
    grid = np.arange(0.0, 100.0001, 10.0)
    t = np.arange(-1.3, 105.0, 3.3)
    r = resample(t, {"boom1_length_m": np.full(t.size, 100.0), "orbit_fraction": t / 5000.0}, grid)
    assert np.all(r.values["boom1_length_m"] == 100.0)
    assert np.max(np.abs(r.values["orbit_fraction"] - grid / 5000.0)) < 1e-15
    assert r.error_estimate["boom1_length_m"] == 0.0 and r.error_estimate["orbit_fraction"] < 1e-15


# --- refusals ------------------------------------------------------------------------------------------------------

GRID = np.arange(0.0, 100.0001, 10.0)
T = np.arange(-0.5, 101.0, 1.0)


def _refused(match: str, *args, **kw):
    with pytest.raises(ResamplingError, match=match) as info:
        resample(*args, **kw)
    assert isinstance(info.value, InputError)  # the CLI's exit 2
    return str(info.value)


def test_refusals_of_the_time_column():
    """A time that does not increase (the row and both times), a time that is not finite (its row), and a grid that
    would need extrapolation past either end beyond the tolerance (both spans and the overshoot)."""
    t = T.copy()
    t[7] = t[6]
    msg = _refused(r"row 8: t = 5\.5 s is not after row 7's t = 5\.5 s", t, {"pitch_rad": T}, GRID, where="f.csv")
    assert msg.startswith("f.csv: the export's time column")
    t = T.copy()
    t[3] = np.nan
    _refused("row 4: the time is nan", t, {"pitch_rad": T}, GRID)
    t = T[3:]
    _refused(r"covers t = 2\.5 to 100\.5 s, the scenario's grid 0 to 100 s: .* past the export's start by 2\.5 s", t,
             {"pitch_rad": t}, GRID)  # fmt: skip
    t = T[:-3]
    _refused(r"past the export's end by 2\.5 s", t, {"pitch_rad": t}, GRID)


def test_within_the_tolerance_the_ends_are_not_extrapolation():
    """A grid end within the tolerance of the export's end takes the end sample (no refusal)."""
    t = np.arange(0.0, 100.0 - 5e-7, 1.0 / 3.0)
    t[-1] = 100.0 - 5e-6  # within 1e-9 * 100 + 1e-6 * 10 = 1.01e-5 s
    r = resample(t, {"pitch_rad": np.sin(0.01 * t)}, GRID)
    assert r.values["pitch_rad"][-1] == np.sin(0.01 * t[-1])


def test_refusals_of_channels():
    """A NaN in a channel or its derivative (the channel, row and time), too few samples for a cubic, a channel of
    the wrong length, a derivative of no channel, an expected frequency or an allowance that is not positive."""
    y = np.sin(0.01 * T)
    y[12] = np.nan
    _refused(r"boom1_tip_v_m: row 13 \(t = 11\.5 s\) is nan", T, {"boom1_tip_v_m": y}, GRID)
    dy = np.cos(0.01 * T)
    dy[2] = np.inf
    _refused(r"d\(pitch_rad\)/dt: row 3 \(t = 1\.5 s\) is inf", T, {"pitch_rad": np.sin(T)}, GRID,
             derivatives={"pitch_rad": dy})  # fmt: skip
    t3 = np.array([-1.0, 50.0, 101.0])
    _refused("3 samples .*needs at least 4", t3, {"pitch_rad": t3}, GRID)
    _refused(r"boom1_tip_v_m: \(5,\) values for 102 times", T, {"boom1_tip_v_m": np.zeros(5)}, GRID)
    _refused("yaw_rad: a derivative, frequency or allowance of no channel", T, {"pitch_rad": T}, GRID,
             derivatives={"yaw_rad": T})  # fmt: skip
    _refused("expected frequencies are positive rad/s", T, {"pitch_rad": T}, GRID, expected_radps={"pitch_rad": -1.0})
    _refused("pitch_rad: the allowed error is a positive number, got 0.0", T, {"pitch_rad": T}, GRID,
             allowed={"pitch_rad": 0.0})  # fmt: skip


def test_coarse_sampling_is_refused_by_name():
    """A tip oscillating at 0.65 rad/s exported every 2 s: refused, naming the channel, the step, the frequency, the
    predicted error, the allowance and the step that would do (PCHIP, 1 % of the scale: x = 2 acos(0.99))."""
    t = np.arange(-0.7, 302.0, 2.0)
    grid = np.arange(0.0, 300.0001, 20.0)
    msg = _refused(
        r"boom1_tip_v_m sampled every 2 s \(t = .* s\) cannot resolve 0\.65 rad/s \(found in its samples, "
        r"amplitude 0\.05",
        t, {"boom1_tip_v_m": 0.05 * np.sin(0.65 * t)}, grid, where="theirs.csv",
    )  # fmt: skip
    need = resolvable_x(PCHIP, 0.01) / 0.65  # the amplitude is the scale: the full-scale threshold
    got = float(re.search(r"steps of at most ([0-9.]+) s are needed", msg).group(1))
    assert got == pytest.approx(need, rel=0.01)  # the frequency and amplitude as estimated from the samples
    assert msg.startswith("theirs.csv: ")


@pytest.mark.parametrize("method", [PCHIP, HERMITE])
def test_acceptance_just_above_the_threshold(method):
    """A full-scale sine at 0.65 rad/s (a tip, allowance 1 % of its scale): steps 5 % below the largest the
    criterion accepts pass, 5 % above are refused (the frequency and amplitude estimates are within 1 %, the
    error model's slope turns 5 % of step into >= 10 % of error); accepted, the true error is within the allowance.
    Cubic Hermite (values and derivatives) accepts x = (384 * 0.01)^(1/4) = 1.4, PCHIP 2 acos(0.99) = 0.28."""
    w, amp = 0.65, 0.05
    grid = np.arange(0.0, 600.0001, 20.0) + 3.0
    h_c = resolvable_x(method, 0.01) / w
    der = method == HERMITE
    for h, ok in ((0.95 * h_c, True), (1.05 * h_c, False)):
        t = np.arange(-0.3 * h, 606.0 + h, h)
        y, dy = amp * np.sin(w * t + 0.4), amp * w * np.cos(w * t + 0.4)
        kw = {"derivatives": {"boom1_tip_v_m": dy}} if der else {}
        if ok:
            r = resample(t, {"boom1_tip_v_m": y}, grid, **kw)
            true = np.max(np.abs(r.values["boom1_tip_v_m"] - amp * np.sin(w * grid + 0.4)))
            assert true <= 0.01 * amp
        else:
            _refused("cannot resolve 0.65 rad/s", t, {"boom1_tip_v_m": y}, grid, **kw)


def test_the_largest_local_step_decides_not_the_mean():
    """Fine 0.2 s steps but a 2 s stretch from 100 to 160 s (the mean step 0.29 s would resolve 0.65 rad/s):
    refused naming the stretch's steps; the same export whose grid has no time in the stretch is accepted (only
    the intervals holding grid times are interpolated)."""
    t = np.concatenate([np.arange(-0.1, 100.0, 0.2), np.arange(100.0, 160.0, 2.0), np.arange(160.0, 400.0, 0.2)])
    y = 0.05 * np.sin(0.65 * t)
    grid = np.arange(0.0, 380.0001, 7.0) + 0.05
    assert 0.65 * float(np.mean(np.diff(t))) < resolvable_x(PCHIP, 0.01)
    _refused(r"boom1_tip_v_m sampled with steps up to 2 s .* cannot resolve 0\.65 rad/s", t, {"boom1_tip_v_m": y},
             grid)  # fmt: skip
    outside = grid[(grid < 99.0) | (grid > 161.0)]
    r = resample(t, {"boom1_tip_v_m": y}, outside)
    assert r.method["boom1_tip_v_m"] == PCHIP and r.max_step_s == pytest.approx(0.2)


def test_an_expected_frequency_is_checked_where_the_samples_alias_it():
    """A tip carrying 0.65 rad/s sampled every 9.8 s (omega h = 6.37 > 2 pi: it aliases to 0.0089 rad/s and its
    samples look well resolved): accepted without the expectation, refused with it (beyond Nyquist: undetectable,
    so a full-scale component is assumed). Below Nyquist the expectation is fitted: a channel without that
    content passes; one with it (0.02 of 0.07: PCHIP's 5 % at x = 0.65 is more than 1 % of the scale) is refused
    naming its amplitude (as fitted at the expected frequency, or as found: the same component)."""
    t = np.arange(-0.7, 5000.0, 9.8)
    grid = np.arange(0.0, 4900.0001, 20.0)
    y = 0.05 * np.sin(0.65 * t)
    r = resample(t, {"boom1_tip_v_m": y}, grid)
    assert r.method["boom1_tip_v_m"] == PCHIP
    _refused(r"cannot resolve 0\.65 rad/s \(the frequency expected of it\): .* beyond pi", t, {"boom1_tip_v_m": y},
             grid, expected_radps={"boom1_tip_v_m": 0.65})  # fmt: skip
    t = np.arange(-0.7, 2400.0, 1.0)  # below Nyquist (x = 0.65)
    grid = np.arange(0.0, 2300.0001, 20.0)
    quiet = 0.05 * np.sin(0.002 * t)
    r = resample(t, {"boom1_tip_v_m": quiet}, grid, expected_radps={"boom1_tip_v_m": 0.65})
    assert r.method["boom1_tip_v_m"] == PCHIP
    loud = quiet + 0.02 * np.sin(0.65 * t)
    _refused(r"cannot resolve 0\.65 rad/s \((the frequency expected of it|found in its samples), amplitude 0\.02", t,
             {"boom1_tip_v_m": loud},
             grid, expected_radps={"boom1_tip_v_m": 0.65})  # fmt: skip


def test_evidence_says_how_a_channel_came_onto_the_grid():
    """The words a check's evidence carries: not resampled, samples picked, or the method, the step and the
    estimate absolute and relative to the channel's scale."""
    t = np.arange(-0.5, 101.0, 1.0)
    r = resample(t, {"pitch_rad": 0.1 * np.sin(0.05 * t)}, GRID)
    text = r.evidence("pitch_rad")
    assert text.startswith("resampled by PCHIP from steps up to 1 s: estimated error ")
    assert f"{r.error_estimate['pitch_rad'] / r.scale['pitch_rad']:.2%} of its scale" in text
    assert "not resampled" in resample(GRID, {"pitch_rad": GRID}, GRID).evidence("pitch_rad")


def test_windows_analysed_in_chunks_give_the_same_verdict(monkeypatch):
    """The windows are analysed a chunk at a time (memory bounded whatever the export's size): one window per chunk
    finds the same unresolved component, with the same message, as all at once."""
    import comparisons.external.resolution as rs

    t = np.arange(-0.7, 3000.0, 2.0)
    grid = np.arange(0.0, 2990.0001, 20.0)
    y = 0.05 * np.sin(0.65 * t) * np.exp(-t / 2000.0)
    with pytest.raises(ResamplingError) as whole:
        resample(t, {"boom1_tip_v_m": y}, grid)
    monkeypatch.setattr(rs, "WINDOW_CHUNK", 1)
    with pytest.raises(ResamplingError) as chunked:
        resample(t, {"boom1_tip_v_m": y}, grid)
    assert str(chunked.value) == str(whole.value)
