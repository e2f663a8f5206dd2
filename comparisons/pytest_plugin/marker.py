"""What one ``@pytest.mark.xval_certify(...)`` asks for, checked and resolved before anything runs.

The marker names the model one of four ways: a registered name (``model="mymodel"``, an ``xval.models`` entry point
or a model registered earlier in the process), a ``"package.module:ATTR"`` reference to a ``ModelSpec``, a
``ModelSpec`` object, or a folder of exported trajectories with their column map (``trajectories=``,
``column_map=``, optionally ``name=``, the map's model). A model that is not registered yet is registered for the
session (``comparisons.core.registry.register``) and unregistered at its end. Paths (trajectories, the column map,
a suite given as a path) are relative to the folder of the test file that carries the marker.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from comparisons.core import registry
from comparisons.core.errors import InputError
from comparisons.external import ExternalModelSpec, load_column_map
from comparisons.runner import check_unique_names
from comparisons.studies.certify import DEFAULT_SUITES, resolve_suites
from scenarios import ScenarioError, check_safe_name
from scenarios.model_interface import ModelSpec

MARKER = "xval_certify"
#: the marker's keyword arguments
KEYWORDS = ("model", "trajectories", "column_map", "name", "suites", "reference", "overrides")


class MarkerError(InputError):
    """A marker whose arguments cannot be used; names the argument."""


@dataclass(frozen=True)
class Case:
    """One scenario of a certification: one pytest item (the ``xval_scenario`` parameter)."""

    key: tuple  # the certification's key (Certification.key)
    suite: str  # the suite's label (its report folder)
    name: str  # the scenario's name (the item's id)


@dataclass
class Certification:
    """A certification the session runs: the model (registered by now), its reference, suites and overrides, and the
    scenarios of its suites in order."""

    model: str
    reference: str
    suites: tuple[str, ...]  # built-in names, or absolute paths to a user's suites
    overrides: tuple[str, ...]
    cases: list[Case] = field(default_factory=list)

    @property
    def key(self) -> tuple:
        return (self.model, self.reference, self.suites, self.overrides)


@dataclass
class Registrations:
    """The models this session registered (to unregister at its end) and the external folders' specs by source."""

    names: list[str] = field(default_factory=list)
    external: dict[tuple[str, str], ModelSpec] = field(default_factory=dict)

    def adopt(self, spec: ModelSpec, what: str) -> str:
        """Register ``spec`` for the session unless the registry already gives this very object under its name."""
        runtime = registry.runtime_specs()
        if runtime.get(spec.name) is spec:
            return spec.name
        if spec.name in runtime:
            raise MarkerError(f"{what}: another model named {spec.name!r} is already registered in this session")
        try:
            installed = registry.get(spec.name)
        except registry.UnknownModelError:
            installed = None
        if installed is spec:
            return spec.name
        if installed is not None:
            raise MarkerError(f"{what}: a model named {spec.name!r} is registered by an installed package (an "
                              f"xval.models entry point): give model={spec.name!r} to certify that one, or give "
                              "yours another name")  # fmt: skip
        registry.register(spec)
        self.names.append(spec.name)
        return spec.name

    def release(self) -> None:
        for name in reversed(self.names):
            registry.unregister(name)
        self.names.clear()
        self.external.clear()


def _strings(value: Any, what: str) -> tuple[str, ...]:
    """A string (comma-separated) or a list of strings, as a tuple of the non-empty ones."""
    if isinstance(value, str):
        items = [x.strip() for x in value.split(",")]
    elif isinstance(value, (list, tuple)) and all(isinstance(x, str) for x in value):
        items = [x.strip() for x in value]
    else:
        raise MarkerError(f"{what}: a list of strings, got {value!r:.80}")
    out = tuple(x for x in items if x)
    if not out:
        raise MarkerError(f"{what}: empty")
    return out


def _path(value: Any, base: Path, what: str) -> Path:
    if not isinstance(value, (str, Path)) or not str(value).strip():
        raise MarkerError(f"{what}: a path (relative to the test file's folder), got {value!r:.80}")
    path = Path(value).expanduser()
    return path if path.is_absolute() else base / path


def suite_specs(specs: Iterable[str], base: Path) -> tuple[str, ...]:
    """Suites as certify takes them: a built-in suite's name as it is; a path (it holds a ``/`` or ends in
    ``.toml``) made absolute against ``base``."""
    out = []
    for spec in specs:
        if "/" in spec or spec.endswith(".toml"):
            path = Path(spec).expanduser()
            out.append(str(path if path.is_absolute() else (base / path).resolve()))
        else:
            out.append(spec)
    return tuple(out)


def _model(kwargs: dict[str, Any], base: Path, reg: Registrations) -> str:
    """The registered name of the marker's model (registering it for the session when it is not yet)."""
    model, folder, cmap_path, name = (kwargs.get(k) for k in ("model", "trajectories", "column_map", "name"))
    if folder is not None or cmap_path is not None:
        if model is not None:
            raise MarkerError("model= and trajectories=/column_map=: give one (a model, or a folder of its exports)")
        if folder is None or cmap_path is None:
            raise MarkerError("trajectories= (a folder of NAME.csv/.parquet) and column_map= (their TOML map) together")
        folder_path = _path(folder, base, "trajectories").resolve()
        map_path = _path(cmap_path, base, "column_map").resolve()
        if not folder_path.is_dir():
            raise MarkerError(f"trajectories={str(folder)!r}: {folder_path} is not a folder")
        source = (str(folder_path), str(map_path))
        if source not in reg.external:
            cmap = load_column_map(map_path)
            reg.external[source] = ExternalModelSpec(folder_path, cmap).spec()
        spec = reg.external[source]
        if name is not None and name != spec.name:
            raise MarkerError(f"name={name!r}: the column map {map_path} names its model {spec.name!r}")
        return reg.adopt(spec, f"trajectories={str(folder)!r}")
    if name is not None:
        raise MarkerError("name=: only with trajectories= and column_map= (the column map's model)")
    if model is None:
        raise MarkerError("model=: required (a registered name, 'package.module:ATTR' or a ModelSpec), or "
                          "trajectories= and column_map=")  # fmt: skip
    if isinstance(model, ModelSpec):
        return reg.adopt(model, f"model={model.name!r}")
    if not isinstance(model, str) or not model.strip():
        raise MarkerError(f"model=: a registered name, 'package.module:ATTR' or a ModelSpec, got {model!r:.80}")
    if ":" in model:
        return reg.adopt(registry.load_spec(model, what="model="), f"model={model!r}")
    registry.get(model)  # UnknownModelError names what is registered
    return model


def resolve(
    args: tuple, kwargs: dict[str, Any], base: Path, reg: Registrations, suites: tuple[str, ...] | None = None,
    extra_overrides: tuple[str, ...] = (),
) -> Certification:  # fmt: skip
    """The certification a marker asks for, every input checked as ``xval certify`` checks it before it runs:
    the model registered, the suites resolved, each scenario loaded with the overrides and accepted by both models.
    ``suites``, ``extra_overrides``: the command line's ``--xval-suites`` and ``--xval-set``."""
    if args:
        raise MarkerError(f"takes keyword arguments only ({', '.join(KEYWORDS)}), got {len(args)} positional")
    unknown = sorted(set(kwargs) - set(KEYWORDS))
    if unknown:
        raise MarkerError(f"{unknown[0]}=: unknown argument (known: {', '.join(KEYWORDS)})")
    model = _model(kwargs, base, reg)
    reference = kwargs.get("reference", registry.DEFAULT_PAIR[0])
    if not isinstance(reference, str):
        raise MarkerError(f"reference=: a registered model's name, got {reference!r:.80}")
    registry.get(reference)
    if reference == model:
        raise MarkerError(f"reference={reference!r}: {model} against itself certifies nothing; give another model")
    if suites is None:
        suites = suite_specs(_strings(kwargs.get("suites", list(DEFAULT_SUITES)), "suites="), base)
    given = kwargs.get("overrides", [])
    given = [given] if isinstance(given, str) else given  # one override (a value may hold commas: [0.3, 0.1])
    if not isinstance(given, (list, tuple)) or not all(isinstance(x, str) and x.strip() for x in given):
        raise MarkerError(f"overrides=: a list of 'key=value' strings (xval's --set), got {given!r:.80}")
    overrides = tuple(given) + tuple(extra_overrides)
    cert = Certification(model, reference, suites, overrides)
    for s in resolve_suites(suites, option="suites="):
        scenarios = s.scenarios(overrides)
        check_unique_names(scenarios)
        for sc in scenarios:
            registry.check_scenario(sc, [model, reference])
        cert.cases += [Case(cert.key, s.label, sc.name) for sc in scenarios]
    return cert


def folder_name(model: str) -> str:
    """The certification's folder under the output folder: the model's name when it is a safe one."""
    try:
        return check_safe_name(model, "model")
    except ScenarioError:
        return "model"
