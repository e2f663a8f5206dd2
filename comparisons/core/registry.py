"""The model registry: every model the suite can run, found through the ``xval.models`` entry-point group.

The suite's own models register exactly as a third-party package does (``pyproject.toml``,
``[project.entry-points."xval.models"]``); :data:`DEFAULT_PAIR` is the one place comparison code names
models, for defaults (its first is the reference of a comparison; the pair is what ``xval validate`` compares).
Model contract: ``scenarios/model_interface.py`` and ``docs/models.md``.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from importlib.metadata import EntryPoint, entry_points
from typing import TYPE_CHECKING, Any

from comparisons.core.errors import InputError
from scenarios.model_interface import ModelSpec

if TYPE_CHECKING:
    from scenarios.schema import Scenario

ENTRY_POINT_GROUP = "xval.models"
#: the models a comparison uses when none are named: the reference (every other model is compared with it) and the
#: model compared with it by default
DEFAULT_PAIR: tuple[str, str] = ("reference", "exudyn")


class UnknownModelError(InputError):
    """A model name that no installed package registers (exit 2)."""


class BadModelError(InputError):
    """An entry point that does not load, or does not give a valid ModelSpec of its own name."""


def _entry_points() -> dict[str, EntryPoint]:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def model_names() -> list[str]:
    """Registered model names, the default pair first, then the others by name."""
    names = set(_entry_points()) | set(_RUNTIME)
    return [n for n in DEFAULT_PAIR if n in names] + sorted(names - set(DEFAULT_PAIR))


#: models registered for this process only (external trajectories given on the command line)
_RUNTIME: dict[str, ModelSpec] = {}


def register(spec: ModelSpec) -> None:
    """Register a model for this process (not through an entry point): e.g. a folder of external trajectories."""
    if spec.name in _entry_points():
        raise BadModelError(f"model {spec.name!r} is already registered by an installed package")
    _RUNTIME[spec.name] = spec
    get.cache_clear()


def unregister(name: str) -> None:
    """Undo :func:`register` for ``name`` (e.g. at the end of a test session that registered it); a model this
    process did not register is left alone."""
    if _RUNTIME.pop(name, None) is not None:
        get.cache_clear()


def runtime_specs() -> dict[str, ModelSpec]:
    """The models registered for this process (:func:`register`), to ship with tasks to Dask workers: a worker is
    another process, which knows only the entry points (docs/models.md, "Registered from Python")."""
    return dict(_RUNTIME)


def adopt(specs: dict[str, ModelSpec]) -> None:
    """In a Dask worker: register the client's runtime models (:func:`runtime_specs`) that this process lacks."""
    new = {name: spec for name, spec in specs.items() if _RUNTIME.get(name) is not spec}
    if new:
        _RUNTIME.update(new)
        get.cache_clear()


@functools.cache
def get(name: str) -> ModelSpec:
    """The registered model ``name``, loaded (its heavy imports stay inside its functions)."""
    if name in _RUNTIME:
        return _RUNTIME[name]
    eps = _entry_points()
    if name not in eps:
        raise UnknownModelError(
            f"model {name!r} is not registered (installed: {', '.join(model_names()) or 'none'}); a model package "
            f"registers itself under the entry-point group {ENTRY_POINT_GROUP!r} (docs/models.md)"
        )
    return _load(eps[name], f"model {name!r}: its entry point", name)


def _load(ep: EntryPoint, where: str, name: str | None) -> ModelSpec:
    """The ModelSpec an entry point names, loaded and checked (of the name ``name``, when one is given)."""
    try:
        spec = ep.load()
    except Exception as exc:  # noqa: BLE001 - a broken third-party package must not crash the suite
        raise BadModelError(f"{where} {ep.value!r} does not load: {exc}") from exc
    if not isinstance(spec, ModelSpec):
        raise BadModelError(f"{where} {ep.value!r} is a {type(spec).__name__}, not a ModelSpec")
    if name is not None and spec.name != name:
        raise BadModelError(f"model {name!r}: its ModelSpec calls itself {spec.name!r}")
    return spec


def load_spec(value: str, what: str = "model") -> ModelSpec:
    """The ModelSpec named by ``"package.module:ATTR"`` (the value an ``xval.models`` entry point would have),
    imported and checked as the registry checks an entry point, without registering it (:func:`register` does);
    BadModelError naming ``what`` when it is not such a reference, does not load or is not a ModelSpec."""
    module, _, attr = value.partition(":")
    if not module.strip() or not attr.strip():
        raise BadModelError(f"{what} {value!r}: a registered model's name, or 'package.module:ATTR' naming a ModelSpec")
    return _load(EntryPoint(name="", value=value, group=ENTRY_POINT_GROUP), what, None)


def parse_model_list(text: str, option: str = "--models") -> tuple[str, ...]:
    """``"reference,exudyn,basilisk"`` -> the names, each registered, no repeats, at least two."""
    names = tuple(s.strip() for s in text.split(",") if s.strip())
    if len(names) < 2:
        raise InputError(
            f"{option}: at least two models separated by commas (the first is the reference), got {text!r}"
        )
    seen = [n for n in names if n != names[0]]
    if len(set(seen)) != len(seen):
        raise InputError(f"{option}: a model is named twice in {text!r}")
    for n in names:
        get(n)
    return names


def check_scenario(scenario: Scenario, models: Iterable[str] = ()) -> dict[str, Any]:
    """Before anything runs: every options table of ``scenario`` names a registered model, and each of ``models``
    accepts its own table (``ModelSpec.parse_options``, the one parse of a run) and the scenario as a whole with
    those options (``ModelSpec.check_scenario``). Returns model -> its parsed options; raises InputError (exit 2)
    naming the scenario and the key."""
    known = model_names()
    for table in scenario.model_tables:
        if table not in known:
            raise UnknownModelError(
                f"{scenario.name}: [{table}]: not a table of the scenario schema (docs/scenarios.md) and no registered "
                f"model of that name, whose options it would be (registered: {', '.join(known) or 'none'})"
            )
    parsed: dict[str, Any] = {}
    for name in dict.fromkeys(models):
        spec = get(name)
        try:
            parsed[name] = spec.options(scenario)
            if spec.check_scenario is not None:
                spec.check_scenario(scenario, parsed[name])
        except ValueError as exc:
            raise InputError(f"{scenario.name}: {exc}") from exc
    return parsed
