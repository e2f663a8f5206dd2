"""A pytest plugin: a model's own repository gates on the suite with its usual test command (``docs/external/
pytest-plugin.md``).

Registered through the ``pytest11`` entry point (``pyproject.toml``), so it loads wherever the suite is installed.
A test marked ``@pytest.mark.xval_certify(model="mymodel", suites=["analytic"])`` that takes the fixture
``xval_scenario`` becomes one item per scenario of the suites (id: the scenario's name); the session certifies the
model once (``comparisons.studies.certify.certify`` on the selected items) and each item passes, fails with the
scenario's evidence, or is skipped when the model does not represent the scenario (``session``); the marker's
arguments are in ``marker``.

Unused, it costs nothing: this module imports only pytest and the standard library, every other import is inside a
hook that has met the marker, and a test without the marker is neither changed nor given an item.
"""

from __future__ import annotations

from collections.abc import Generator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from comparisons.pytest_plugin.marker import Registrations
    from comparisons.pytest_plugin.session import Run, ScenarioVerdict, Settings

MARKER = "xval_certify"
FIXTURE = "xval_scenario"
#: the folder of certificates beside a JUnit report (``--junitxml``), and the default one without it (at the rootdir)
BESIDE_JUNIT = "xval-conformance"
DEFAULT_OUT = ".xval"


class _State:
    """The session's certifications by key, and the models the session registered."""

    def __init__(self) -> None:
        from comparisons.pytest_plugin.marker import Registrations

        self.runs: dict[tuple, Run] = {}
        self.registrations: Registrations = Registrations()
        self.settings: Settings | None = None


_STATE = pytest.StashKey[_State]()


def __getattr__(name: str) -> Any:
    """``ScenarioVerdict`` (the fixture's type, for annotations) imported when asked for, not when the plugin loads."""
    if name == "ScenarioVerdict":
        from comparisons.pytest_plugin.session import ScenarioVerdict

        return ScenarioVerdict
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("xval", "model conformance against deploying-boom-xval (docs/external/pytest-plugin.md)")
    group.addoption("--xval-out", metavar="DIR", default=None,
                    help=f"folder of the certificates (DIR/MODEL/conformance.md); default: {BESIDE_JUNIT}/ beside "
                    f"the --junitxml report, else {DEFAULT_OUT}/ at the rootdir")  # fmt: skip
    group.addoption(
        "--xval-workers",
        metavar="N",
        type=int,
        default=None,
        help="local Dask worker processes for the model runs (default 0: one after the other, here)",
    )
    group.addoption(
        "--xval-suites",
        metavar="A,B",
        default=None,
        help="run these suites instead of each marker's (built-in names or paths, comma-separated)",
    )
    group.addoption(
        "--xval-set",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        help="override a scenario key in every certified scenario (xval's --set; repeatable)",
    )
    group.addoption(
        "--xval-plots",
        action="store_true",
        default=False,
        help="write the PNG plots of each suite's report (needs matplotlib; the verdicts are the same)",
    )
    parser.addini("xval_out", "folder of the certificates (as --xval-out; relative to the rootdir)", default=None)
    parser.addini("xval_workers", "as --xval-workers", default=None)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        f"{MARKER}(model=..., suites=[...], reference='reference', overrides=[...], trajectories=..., column_map=..., "
        f"name=...): one item per scenario of the suites, judged against the reference model (the test takes the "
        f"{FIXTURE} fixture; docs/external/pytest-plugin.md)",
    )


def pytest_unconfigure(config: pytest.Config) -> None:
    state = config.stash.get(_STATE, None)
    if state is not None:
        state.registrations.release()


def _state(config: pytest.Config) -> _State:
    if _STATE not in config.stash:
        config.stash[_STATE] = _State()
    return config.stash[_STATE]


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    mark = metafunc.definition.get_closest_marker(MARKER)
    if mark is None:
        return
    if FIXTURE not in metafunc.fixturenames:
        pytest.fail(f"{metafunc.definition.nodeid}: @pytest.mark.{MARKER}: the test must take the {FIXTURE} "
                    "fixture (one item per scenario)", pytrace=False)  # fmt: skip
    from comparisons.core.errors import InputError
    from comparisons.pytest_plugin.marker import resolve, suite_specs
    from comparisons.pytest_plugin.session import Run
    from scenarios import ScenarioError

    config = metafunc.config
    state = _state(config)
    given = config.getoption("--xval-suites")
    problem = None
    try:
        suites = None
        if given is not None:
            names = tuple(x.strip() for x in given.split(",") if x.strip())
            if not names:
                raise InputError("--xval-suites: no suite named")
            suites = suite_specs(names, config.invocation_params.dir)
        cert = resolve(mark.args, dict(mark.kwargs), Path(metafunc.definition.path).parent, state.registrations,
                       suites, tuple(config.getoption("--xval-set")))  # fmt: skip
    except (InputError, ScenarioError) as exc:
        problem = str(exc)
    if problem is not None:  # outside the except clause: the message alone, no chained traceback
        pytest.fail(f"{metafunc.definition.nodeid}: @pytest.mark.{MARKER}: {problem}", pytrace=False)
    state.runs.setdefault(cert.key, Run(cert))
    names = [c.name for c in cert.cases]
    ids = [c.name if names.count(c.name) == 1 else f"{c.suite}/{c.name}" for c in cert.cases]
    marks = [pytest.mark.xdist_group(f"xval-{cert.model}")] if config.pluginmanager.hasplugin("xdist") else []
    metafunc.parametrize(FIXTURE, [pytest.param(c, id=i, marks=marks) for c, i in zip(cert.cases, ids)],
                         indirect=True)  # fmt: skip


def _out_base(config: pytest.Config) -> Path:
    """--xval-out (from the invocation folder), else the ini's xval_out (from the rootdir), else beside the JUnit
    report, else .xval at the rootdir."""
    given = config.getoption("--xval-out")
    if given:
        return config.invocation_params.dir / Path(given).expanduser()
    ini = config.getini("xval_out")
    if ini:
        return config.rootpath / Path(str(ini)).expanduser()
    junit = getattr(config.option, "xmlpath", None)
    if junit:
        return (config.invocation_params.dir / Path(junit).expanduser()).parent / BESIDE_JUNIT
    return config.rootpath / DEFAULT_OUT


def _workers(config: pytest.Config) -> int:
    value: Any = config.getoption("--xval-workers")
    if value is None:
        value = config.getini("xval_workers")
        try:
            value = int(value) if value not in (None, "") else 0
        except ValueError:
            raise pytest.UsageError(f"xval_workers: an integer, got {value!r}") from None
    from comparisons.core.errors import InputError
    from comparisons.core.executor import check_workers

    try:
        return check_workers(value) or 0
    except InputError as exc:
        raise pytest.UsageError(str(exc).replace("--workers", "--xval-workers")) from None


def pytest_collection_finish(session: pytest.Session) -> None:
    """Which scenarios of each certification this session runs (after -k, -m, --lf ...), and each one's folder."""
    state = session.config.stash.get(_STATE, None)
    if state is None:
        return
    from comparisons.pytest_plugin.marker import folder_name
    from comparisons.pytest_plugin.session import Settings

    for item in session.items:
        case = getattr(item, "callspec", None) and item.callspec.params.get(FIXTURE)
        if case is not None and case.key in state.runs:
            state.runs[case.key].selected.add(case.name)
    base = _out_base(session.config)
    taken: set[str] = set()
    for run in state.runs.values():
        if not run.selected:
            continue
        folder = stem = folder_name(run.cert.model)
        k = 1
        while folder in taken:  # a second certification of the same model (other suites or overrides)
            k += 1
            folder = f"{stem}-{k}"
        taken.add(folder)
        run.out_dir = base / folder
    state.settings = Settings(base, _workers(session.config), bool(session.config.getoption("--xval-plots")),
                              ("pytest", *session.config.invocation_params.args))  # fmt: skip


@pytest.fixture
def xval_scenario(request: pytest.FixtureRequest) -> ScenarioVerdict:
    """One scenario's judged result in the certification its test's ``xval_certify`` marker asks for (certified on
    the first use in the session); the test fails after its body when the scenario does not pass."""
    case = getattr(request, "param", None)
    state = request.config.stash.get(_STATE, None)
    if case is None or state is None or case.key not in state.runs:
        pytest.fail(f"{FIXTURE}: mark the test @pytest.mark.{MARKER}(model=..., suites=[...])", pytrace=False)
    assert state.settings is not None
    verdict = state.runs[case.key].verdict(case, state.settings)
    request.node.user_properties += [("xval_verdict", verdict.verdict), ("xval_certificate", str(verdict.certificate))]
    return verdict


@pytest.hookimpl(wrapper=True)
def pytest_pyfunc_call(pyfuncitem: pytest.Function) -> Generator[None, Any, Any]:
    """After the test's body: a scenario that does not pass fails the item, with its evidence as the message."""
    result = yield
    verdict = pyfuncitem.funcargs.get(FIXTURE)
    if verdict is not None and pyfuncitem.get_closest_marker(MARKER) is not None and not verdict.passed:
        pytest.fail(verdict.evidence, pytrace=False)
    return result


def pytest_terminal_summary(terminalreporter: Any, exitstatus: int, config: pytest.Config) -> None:
    state = config.stash.get(_STATE, None)
    if state is None:
        return
    lines = [line for line in (run.summary() for run in state.runs.values()) if line]
    if lines:
        terminalreporter.section("xval conformance")
        for line in lines:
            terminalreporter.write_line(line)
