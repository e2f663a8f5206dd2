"""Options of the Basilisk model (the ``[basilisk]`` table of a scenario), validated with documented ranges.

Every numeric option has a closed range and its reason (``OPTION_RANGES``, the table in
``docs/basilisk-model.md``); an invalid value raises ``ValueError`` whose message names the key
(``basilisk.links_per_boom: ...``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

#: the model's name: its options table [basilisk], its registration (SPEC.name), the model of its trajectories
TABLE = "basilisk"
#: key -> (lo, hi, unit, reason); integers are marked in INTEGER_OPTIONS
OPTION_RANGES: dict[str, tuple[float, float, str, str]] = {
    "links_per_boom": (1, 64, "-", "the convergence parameter; 64 links (128 joint angles) per boom is ~4x converged"),
    "step_s": (1e-4, 100.0, "s", "largest integration step, also the hold interval of the per-link tidal loads"),
    "max_step_fastest_mode": (
        0.01,
        2.5,
        "rad",
        "h * omega_max of the stiffest link mode; RK4 is unstable above 2.83 and inaccurate near it",
    ),
    "steps_per_revolution": (10.0, 1e5, "-", "steps per revolution of the hub's initial inertial rate"),
}
INTEGER_OPTIONS = frozenset({"links_per_boom"})
CHOICES: dict[str, tuple[str, ...]] = {
    "integrator": ("rk4", "rkf45", "rkf78"),
    "root_spring": ("half_segment", "uniform"),
    "tidal_loads": ("per_link", "hub_only"),
    "load_hold": ("extrapolated", "step_start"),
}


@dataclass(frozen=True)
class BasiliskOptions:
    """Settings of the Basilisk lumped-boom model (``docs/basilisk-model.md``, "Options").

    ``links_per_boom``: rigid links per flexible boom (the convergence parameter). ``step_s``: largest step of
    Basilisk's dynamics task (the integrator step, and the interval over which the per-link tidal loads are held).
    ``max_step_fastest_mode``: the step also satisfies h * omega_max <= this, omega_max the highest natural
    frequency of the clamped link chain. ``steps_per_revolution``: and h <= 2 pi / (this * |omega_BN(0)|).
    ``integrator``: Basilisk's fixed-step RK4 or its adaptive RKF45 / RKF78 (adaptive inside each task step).
    ``root_spring``: ``half_segment`` (root spring 2 EI / l: the root joint represents half a link of curvature,
    second-order convergence) or ``uniform`` (every spring EI / l: first order). ``tidal_loads``: ``per_link``
    (Basilisk's GravityGradientEffector on the whole spacecraft plus the per-link tidal loads, see the docs) or
    ``hub_only`` (Basilisk's GravityGradientEffector alone: the booms feel no tidal bending; for comparison).
    ``load_hold``: the per-link loads are constant over a step: ``extrapolated`` (to the step midpoint from the
    last two steps: second order in the step) or ``step_start`` (the state at the step start: first order).
    """

    links_per_boom: int = 8
    step_s: float = 1.0
    max_step_fastest_mode: float = 1.0
    steps_per_revolution: float = 200.0
    integrator: str = "rk4"
    root_spring: str = "half_segment"
    tidal_loads: str = "per_link"
    load_hold: str = "extrapolated"

    def settings(self) -> dict[str, Any]:
        """The options as the plain dict written to ``df.attrs["model_settings"]``."""
        return asdict(self)


def _number(key: str, value: Any, integer: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        kind = "an integer" if integer else "a number"
        raise ValueError(f"basilisk.{key}: expected {kind}, got {value!r}")
    if integer and not isinstance(value, int):
        raise ValueError(f"basilisk.{key}: expected an integer, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"basilisk.{key}: must be finite, got {value!r}")
    lo, hi, unit, reason = OPTION_RANGES[key]
    if not lo <= value <= hi:
        raise ValueError(
            f"basilisk.{key}: {value!r} is outside the documented range [{lo:g}, {hi:g}] {unit} ({reason})"
        )
    return value


def parse_options(table: Mapping[str, Any] | None) -> BasiliskOptions:
    """Validate a scenario's ``[basilisk]`` table and return the options (defaults for missing keys).

    Raises ``ValueError`` naming the key (``basilisk.KEY: ...``) for an unknown key, a wrong type, a value outside
    its documented range or a string not among its choices.
    """
    if table is None:
        table = {}
    if not isinstance(table, Mapping):
        raise ValueError(f"basilisk: expected a table, got {table!r}")
    known = set(OPTION_RANGES) | set(CHOICES)
    values: dict[str, Any] = {}
    for key, value in table.items():
        if key not in known:
            raise ValueError(f"basilisk.{key}: unknown key (known: {sorted(known)})")
        if key in CHOICES:
            if not isinstance(value, str) or value not in CHOICES[key]:
                raise ValueError(f"basilisk.{key}: must be one of {list(CHOICES[key])}, got {value!r}")
            values[key] = value
        else:
            integer = key in INTEGER_OPTIONS
            num = _number(key, value, integer)
            values[key] = int(num) if integer else float(num)
    return BasiliskOptions(**values)


#: what the model represents (scenarios.model_interface.CAPABILITIES); "deployment" is missing: no Basilisk
#: effector lets material flow out of the hub onto a growing chain (docs/basilisk-model.md, "Capabilities")
CAPABILITIES = frozenset(
    {
        "flexible_booms",
        "rigid_booms",
        "eccentric_orbit",
        "gravity_off",
        "gravity_gradient_on_booms",
        "attachment_offsets",
        "skew_booms",
        "initial_deflection",
        "anisotropic_bending",
        "commanded_hub_torque",
    }
)
