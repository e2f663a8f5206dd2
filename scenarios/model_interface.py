"""What a model of the problem must provide, and what a scenario asks of a model (``docs/models.md``).

A model is any package that registers a :class:`ModelSpec` under the entry-point group ``xval.models``
(``pyproject.toml``: ``[project.entry-points."xval.models"] NAME = "package.module:SPEC"``); the built-in
models register the same way a third-party one does. The comparisons find models only through that
registry (``comparisons/core/registry.py``); nothing in ``scenarios/`` names a model.

The contract (options owned by the model, parsed once per run and handed to everything that needs them):

* ``parse_options(table) -> options`` validates the model's own options table of a scenario (``[NAME]``), raising
  ``ValueError`` whose message names the key; the suite calls it once per scenario and model
  (:meth:`ModelSpec.options`) and passes the result on (``scenarios.tables.Table`` reads a table against a model's
  own documented ranges);
* ``simulate(scenario, options, *, progress=False) -> pandas.DataFrame`` in the trajectory schema
  (``docs/trajectory.md``), on the scenario's output grid;
* a failure raises :class:`ModelFailure` (or a subclass) carrying the failure time ``t_s`` and the
  ``partial`` trajectory computed before it; interrupts (KeyboardInterrupt and the like) pass through;
* ``capabilities``: the features of :data:`CAPABILITIES` the model represents, a set, or a function of the options
  (a model whose options select another element may represent more). A scenario that needs more
  (:func:`required_capabilities`) is reported *not applicable* for that model, naming what is missing: never run
  silently wrong, never skipped silently;
* ``check_scenario(scenario, options)`` (optional) refuses a scenario the model cannot run within its own bounds
  (e.g. the steps its step rule implies), raising ``ValueError`` naming the key to change.

Apart from the contract, :class:`RunHints` tell the suite's runner how it may schedule and store the runs (none of
them changes a result), and :class:`StudyHooks` what the suite's studies may ask of the model.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario

#: every capability a scenario can require, and what it means
CAPABILITIES: dict[str, str] = {
    "flexible_booms": "booms that bend (finite bending stiffness, rigid = false)",
    "rigid_booms": "booms that do not bend (rigid = true)",
    "deployment": "booms whose deployed length changes in time (material flowing out of the hub)",
    "eccentric_orbit": "an orbit with eccentricity > 0",
    "gravity_off": "no gravitational forces (orbit.gravity = false)",
    "gravity_gradient_on_booms": "tidal (gravity-gradient) forces on the boom material, bending the booms",
    "attachment_offsets": "booms attached away from the hub centre of mass",
    "skew_booms": "boom axes not along a hub axis",
    "initial_deflection": "booms deflected at t = 0 (tip_v/w_initial_fraction)",
    "anisotropic_bending": "different bending stiffness in the two bending planes of a boom",
    "driven_hub": "a prescribed hub rotation about a hub axis ([hub_drive]): the hub's attitude is a given function of "
    "time, the drive takes the reaction",
    "commanded_hub_torque": "a commanded torque on the hub, a time table in hub axes ([hub_torque]): body-fixed, "
    "it turns with the hub",
    "tip_masses": "a tip body on a boom: tip_mass_kg > 0 or tip_inertia_kgm2 with J_y = J_z (about the boom axis)",
    "asymmetric_tip_inertia": "a tip body whose transverse moments differ (tip_inertia_kgm2 with J_y != J_z)",
    "asymmetric_tip_inertia_on_flexible_booms": "a tip body with J_y != J_z on a boom that bends (rigid = false): the "
    "body turns with the tip slope, and its inertia about the two transverse axes depends on its twist about the "
    "boom axis",
    "varying_properties": "boom density or bending stiffness varying along the material ([booms.distribution] or "
    "[booms.taper], scenarios/distribution.py)",
}


def _along_axis(v: tuple[float, float, float]) -> bool:
    a = np.abs(np.asarray(v, dtype=float))
    return bool(np.sum(a > 1e-12 * a.max()) == 1)


def required_capabilities(scenario: Scenario) -> frozenset[str]:
    """The capabilities of :data:`CAPABILITIES` a model needs to represent ``scenario`` faithfully."""
    need: set[str] = set()
    booms = scenario.booms
    if any(not b.rigid for b in booms):
        need.add("flexible_booms")
        if scenario.orbit.gravity:
            need.add("gravity_gradient_on_booms")
    if any(b.rigid for b in booms):
        need.add("rigid_booms")
    if any(not b.profile.is_fixed for b in booms):
        need.add("deployment")
    if scenario.orbit.eccentricity > 0.0:
        need.add("eccentric_orbit")
    if not scenario.orbit.gravity:
        need.add("gravity_off")
    if any(any(abs(x) > 0.0 for x in b.attach_m) for b in booms):
        need.add("attachment_offsets")
    if any(not (_along_axis(b.direction) and _along_axis(b.normal)) for b in booms):
        need.add("skew_booms")
    if any(b.tip_v_initial_fraction or b.tip_w_initial_fraction for b in booms):
        need.add("initial_deflection")
    if any(
        not b.rigid
        and (
            b.bending_stiffness_v_Nm2 != b.bending_stiffness_w_Nm2
            or (b.distribution is not None and b.distribution.is_anisotropic())
        )
        for b in booms
    ):
        need.add("anisotropic_bending")
    if any(b.distribution is not None for b in booms):
        need.add("varying_properties")
    if scenario.hub_drive is not None:
        need.add("driven_hub")
    if scenario.hub_torque is not None:
        need.add("commanded_hub_torque")
    if any(b.has_tip_body for b in booms):
        need.add("tip_masses")
    if any(b.tip_inertia_kgm2[1] != b.tip_inertia_kgm2[2] for b in booms):
        need.add("asymmetric_tip_inertia")
        if any(not b.rigid and b.tip_inertia_kgm2[1] != b.tip_inertia_kgm2[2] for b in booms):
            need.add("asymmetric_tip_inertia_on_flexible_booms")
    return frozenset(need)


@dataclass(frozen=True)
class Refinement:
    """One point of a model's own convergence study: the overrides that set its discretisation there."""

    study: str  # what is refined, e.g. "reference modes"
    resolution: float  # larger is finer (modes, elements, 1 / time step)
    overrides: tuple[str, ...]  # --set overrides of the model's options table


def finest(points: list[Refinement]) -> tuple[str, ...]:
    """The overrides of the finest point of every study, merged (later studies win on a shared key)."""
    best: dict[str, Refinement] = {}
    for p in points:
        if p.study not in best or p.resolution > best[p.study].resolution:
            best[p.study] = p
    merged: dict[str, str] = {}
    for p in best.values():
        for o in p.overrides:
            merged[o.split("=", 1)[0]] = o
    return tuple(merged.values())


class ModelFailure(RuntimeError):
    """A model could not finish the scenario. ``t_s``: the failure time (None before the first output);
    ``partial``: the trajectory up to it in the schema (None when no output row exists)."""

    def __init__(self, message: str, t_s: float | None = None, partial: pd.DataFrame | None = None):
        super().__init__(message)
        self.t_s = t_s
        self.partial = partial


#: parsed options by (model, parse function, table): the one parse of each table (ModelSpec.options)
_PARSED: dict[tuple[str, int, str], Any] = {}
_PARSED_MAX = 4096


@dataclass(frozen=True)
class RunHints:
    """How the suite's runner may schedule and store a model's runs; none of them changes a result."""

    #: a rough estimate of ``simulate(scenario, options)``'s wall time in seconds, without running it: parallel
    #: validation starts the longest runs first so that the workers finish together. It orders the runs and nothing
    #: else, so a poor estimate costs wall time, never a result; None: unknown (counted as 1 s)
    cost_estimate_s: Callable[[Scenario, Any], float] | None = None
    cacheable: bool = True  # False: never cache its trajectories (e.g. files that may change under the same name)
    #: packages whose source the model's results depend on beyond the one holding ``simulate`` and ``scenarios/``
    #: (both always count): part of its code fingerprint, so a stored result of other code is never reused
    source_packages: tuple[str, ...] = ()
    #: what the model's results depend on besides the scenario and its options, as a string, when it is not the source
    #: of the package holding ``simulate`` (plus ``source_packages``): e.g. the digest of the files an external model
    #: reads for this scenario. None (the default): the suite fingerprints that source itself. A hook that returns
    #: None means the results cannot be fingerprinted: they are never cached or reused
    fingerprint: Callable[[Scenario], str | None] | None = None


@dataclass(frozen=True)
class StudyHooks:
    """What the suite's studies may ask of a model beyond a run (each optional)."""

    #: its convergence parameters around the scenario's options (``xval converge``, ``xval converged``)
    refinements: Callable[[Scenario, Any], list[Refinement]] | None = None
    #: named physics switches (``xval paper --switches``): switch name -> its --set overrides for this scenario, e.g.
    #: {"foreshortening off": ("reference.foreshortening=false",)}; "refined" doubles the model's discretisation
    switches: Callable[[Scenario, Any], dict[str, tuple[str, ...]]] | None = None


@dataclass(frozen=True)
class ModelSpec:
    """One model, as its package registers it under the ``xval.models`` entry-point group."""

    name: str  # the name users type (--models NAME) and the options table of a scenario ([NAME])
    version: str
    description: str
    parse_options: Callable[[Mapping[str, Any]], Any]  # the model's [NAME] table -> its options (once per run)
    simulate: Callable[..., pd.DataFrame]  # simulate(scenario, options, *, progress=False) -> DataFrame
    #: the capabilities it represents: a set, or a function of its parsed options
    capabilities: frozenset[str] | Callable[[Any], frozenset[str]]
    column_prefix: str = ""  # prefix of the model's extra trajectory columns ("ref_", "exu_")
    check_scenario: Callable[[Scenario, Any], None] | None = None  # its own bounds on a whole scenario
    hints: RunHints = field(default_factory=RunHints)
    studies: StudyHooks = field(default_factory=StudyHooks)

    def __post_init__(self) -> None:
        if not callable(self.parse_options) or not callable(self.simulate):
            raise ValueError(f"model {self.name!r}: parse_options and simulate must be callables")
        if not callable(self.capabilities):
            self._known(frozenset(self.capabilities))

    def _known(self, caps: frozenset[str]) -> frozenset[str]:
        unknown = set(caps) - set(CAPABILITIES)
        if unknown:
            raise ValueError(
                f"model {self.name!r}: unknown capabilities {sorted(unknown)} (known: {sorted(CAPABILITIES)})"
            )
        return caps

    def options(self, scenario: Scenario) -> Any:
        """The scenario's ``[NAME]`` table parsed (``ValueError`` naming the key). A table is parsed once per process:
        the parsed options of a table already seen are returned again (``parse_options`` is a pure function of the
        table, and options objects are not changed by their users), so the checks before a run, the identity, the
        cost estimate and the run itself share one parse."""
        import json

        table = scenario.model_table(self.name)
        key = (self.name, id(self.parse_options), json.dumps(table, sort_keys=True, default=str))
        if key not in _PARSED:
            if len(_PARSED) >= _PARSED_MAX:
                _PARSED.clear()
            _PARSED[key] = self.parse_options(table)
        return _PARSED[key]

    def capabilities_with(self, options: Any) -> frozenset[str]:
        """What the model represents with these options."""
        caps = self.capabilities(options) if callable(self.capabilities) else self.capabilities
        return self._known(frozenset(caps))

    def default_capabilities(self) -> frozenset[str]:
        """What it represents with its default options (an empty table): what ``xval models`` lists."""
        return self.capabilities_with(self.parse_options({}))

    def missing(self, scenario: Scenario, options: Any = None) -> list[str]:
        """What this model, with ``options`` (None: the scenario's table parsed here), lacks for ``scenario`` (empty:
        applicable), each as a readable reason."""
        have = self.capabilities_with(self.options(scenario) if options is None else options)
        return [f"{c}: {CAPABILITIES[c]}" for c in sorted(required_capabilities(scenario) - have)]


def package_version() -> str:
    """The suite's installed version (``deploying-boom-xval``), ``0+unknown`` when it runs from a source tree that
    is not installed: a model of the suite reports it unless it has a version of its own, and every trajectory's
    metadata records it (``scenarios.trajectory.metadata``)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("deploying-boom-xval")
    except PackageNotFoundError:  # running from a source tree
        return "0+unknown"


def interrupt_cause(exc: BaseException | None) -> BaseException | None:
    """The KeyboardInterrupt / SystemExit (any BaseException that is not an Exception) in ``exc``'s chain, if any:
    a signal handler that raises inside compiled code can surface as ``SystemError: ... returned a result with an
    exception set``, the interrupt as its cause. Models re-raise it, so that an interrupt is never a failure."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if not isinstance(exc, Exception):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None
