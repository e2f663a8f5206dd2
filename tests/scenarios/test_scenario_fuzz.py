"""Property test: a mutated library scenario is either a valid Scenario or a ScenarioError naming a key.

Mutations of the raw TOML tables of library scenarios: a value replaced by another type (bool, huge or negative
integer, NaN, inf, 1e300, 5e-324, string, path-like string, list, table, None), a number rescaled by 1e300 /
1e-300 / -1, a key deleted, an unknown key added, a table replaced by a scalar, a list by a scalar. Whatever
comes out, ``Scenario.from_dict`` (and ``scenarios.load`` with ``--set``-style overrides) must either return a
Scenario that respects the implied bounds or raise ScenarioError whose message starts with a key of the
scenario; never another exception (TypeError, OverflowError, ZeroDivisionError, ...) and never a hang.

Bounded for CI: 300 + 150 examples, derandomized (the same examples every run), no deadline; ~5 s in total.
"""

from __future__ import annotations

import copy
import math
import tomllib

import pytest

hypothesis = pytest.importorskip("hypothesis")  # in the test environment; see the final report if missing
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from scenarios import ScenarioError, library_paths, load  # noqa: E402
from scenarios.schema import MAX_OUTPUT_SAMPLES, Scenario  # noqa: E402

NAMES = sorted(library_paths())
RAW = {name: tomllib.loads(path.read_text()) for name, path in library_paths().items()}
TOP_KEYS = ("name", "title", "source", "assumptions", "tags", "orbit", "hub", "booms", "initial", "output")
TOP_KEYS += ("reference", "exudyn", "criteria", "scenario")
SETTINGS = settings(
    max_examples=300, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None
)

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.sampled_from([10**400, -(10**400), 10**5000, 2**63, -(2**63) - 1]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300, 5e-324, 0.0, -0.0]),
    st.text(max_size=12),
    st.sampled_from(["../../../x", "/etc/passwd", "a\x00b", "x" * 300, ".hidden", ""]),
)
values = st.one_of(
    scalars,
    st.lists(scalars, max_size=4),
    st.lists(st.lists(scalars, max_size=3), max_size=3),
    st.dictionaries(st.text(min_size=1, max_size=8), scalars, max_size=3),
)
extra_keys = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_0123456789", min_size=1, max_size=20)


def paths(node, prefix=()):
    """Every key / index path into the nested tables and lists."""
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        out.append((*prefix, k))
        out += paths(v, (*prefix, k))
    return out


def container(data, path):
    node = data
    for k in path[:-1]:
        node = node[k]
    return node


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(NAMES))
    data = copy.deepcopy(RAW[name])
    for _ in range(draw(st.integers(1, 3))):
        all_paths = paths(data)
        if not all_paths:
            break
        path = draw(st.sampled_from(all_paths))
        parent, key = container(data, path), path[-1]
        op = draw(st.sampled_from(["replace", "rescale", "delete", "extra", "scalarize"]))
        if op == "replace":
            parent[key] = draw(values)
        elif op == "rescale" and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            factor = draw(st.sampled_from([1e300, 1e-300, -1.0, 10**400, 0]))
            try:  # an int factor keeps the value exact (a 400-digit integer), a float one may overflow to inf
                parent[key] = int(parent[key]) * factor if isinstance(factor, int) else parent[key] * factor
            except (OverflowError, ValueError):  # the value was already huge, NaN or inf
                parent[key] = factor
        elif op == "delete" and isinstance(parent, dict):
            del parent[key]
        elif op == "extra" and isinstance(parent[key], dict):
            parent[key][draw(extra_keys)] = draw(values)
        elif op == "scalarize" and isinstance(parent[key], (dict, list)):
            parent[key] = draw(scalars)
        else:
            parent[key] = draw(values)
    return data


def names_a_key(message: str, data) -> bool:
    candidates = set(TOP_KEYS) | {str(k) for k in (data if isinstance(data, dict) else {})}
    return any(message.startswith(k) and message[len(k) : len(k) + 1] in (":", ".", "[") for k in candidates)


def check_result(sc: Scenario) -> None:
    """A scenario that validates respects the bounds the models rely on."""
    assert math.isfinite(sc.output.duration_s) and sc.output.step_s > 0
    assert len(sc.times_s()) <= MAX_OUTPUT_SAMPLES + 2
    for b in sc.booms:
        assert all(math.isfinite(t) for t in b.profile.t_s)


@SETTINGS
@given(mutated())
def test_mutated_scenarios_validate_or_name_a_key(data):
    """Scenario.from_dict on a mutated library table: a bounded Scenario, or ScenarioError starting with a key."""
    try:
        sc = Scenario.from_dict(data)
    except ScenarioError as exc:
        assert names_a_key(str(exc), data), str(exc)
        assert len(str(exc)) < 2000, "messages stay short (reprs are truncated)"
    else:
        check_result(sc)


def numeric_keys(name):
    """Dotted override keys of every scalar in one library scenario (booms by 1-based index)."""
    out = []
    for path in paths(RAW[name]):
        value = container(RAW[name], path)[path[-1]]
        if isinstance(value, (dict, list)) or any(isinstance(k, int) for k in path[2:]):
            continue
        if path[0] == "booms" and len(path) == 3:
            out.append(f"booms.{path[1] + 1}.{path[2]}")
        elif path[0] != "booms" and all(isinstance(k, str) for k in path):
            out.append(".".join(path))
    return out


override_values = st.sampled_from(
    ["1e400", "-1e400", "nan", "inf", "-inf", "1e300", "-1", "0", "true", "[1, 2]", "[true, true, true]", "'x'",
     "'../x'", "{a = 1}", "9" * 400, "9" * 5000, "[" * 300 + "]" * 300, "5e-324", "1e-300", "abc", ""]
)  # fmt: skip


@settings(max_examples=150, derandomize=True, deadline=None, database=None)
@given(
    st.sampled_from(NAMES).flatmap(lambda n: st.tuples(st.just(n), st.sampled_from(numeric_keys(n)))), override_values
)
def test_overrides_validate_or_name_the_key(name_key, value):
    """scenarios.load with one --set of a hostile value on an existing key: a bounded Scenario, or ScenarioError
    naming a key of the scenario or the --set item."""
    name, key = name_key
    try:
        sc = load(name, [f"{key}={value}"])
    except ScenarioError as exc:
        message = str(exc).removeprefix(f"{name}.toml: ")
        assert message.startswith("--set ") or names_a_key(message, RAW[name]), message
    else:
        check_result(sc)
