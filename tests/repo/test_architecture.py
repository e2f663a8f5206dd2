"""Architecture rules: the models are independent, comparisons are layered, heavy dependencies load lazily."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import tool

ROOT = Path(__file__).resolve().parents[2]


def test_import_contracts_hold():
    """import-linter (contracts in pyproject.toml): reference_model and exudyn_model never import each other or
    comparisons, and scenarios imports no model. A violation makes lint-imports exit non-zero."""
    exe = tool("lint-imports")
    assert exe, "import-linter must be installed (pip install -e .[test])"
    proc = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "4 kept, 0 broken" in proc.stdout


def test_contracts_detect_a_violation(tmp_path):
    """The contract set is not vacuous: a copy of the tree where reference_model imports exudyn_model fails."""
    for name in ("scenarios", "reference_model", "exudyn_model", "basilisk_model", "comparisons"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    bad = tmp_path / "reference_model" / "leak.py"
    bad.write_text("import exudyn_model\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; sys.path.insert(0, '.'); from importlinter.cli import lint_imports_command;"
            " sys.exit(lint_imports_command())",
        ],  # fmt: skip
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert proc.returncode != 0, proc.stdout


@pytest.mark.parametrize(
    "module", ["scenarios", "reference_model", "exudyn_model", "basilisk_model", "comparisons.cli"]
)
def test_heavy_dependencies_are_imported_lazily(module):
    """Importing the core packages or the CLI must not pull in exudyn, rerun or matplotlib."""
    heavy = "('exudyn', 'Basilisk', 'rerun', 'matplotlib')"
    code = f"import sys, {module}; print(sorted(m for m in {heavy} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("command", [["check", "."], ["format", "--check", "."]])
def test_ruff_lint_and_format_clean(command):
    """The tree is ruff-clean (rules and line length in pyproject.toml), so style never drifts between sessions."""
    exe = tool("ruff")
    assert exe, "ruff must be installed (pip install -e .[test])"
    proc = subprocess.run([exe, *command], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_no_import_cycles():
    """No module imports (directly or through others) a module that imports it back, lazy imports included (the
    issue found sweep <-> stability_map and schema <-> criteria): grimp's import graph of every package."""
    import grimp

    packages = ("scenarios", "reference_model", "exudyn_model", "basilisk_model", "comparisons")
    graph = grimp.build_graph(*packages)
    cycles = []
    for module in sorted(graph.modules):
        for imported in graph.find_modules_directly_imported_by(module):
            if imported != module and graph.find_shortest_chain(importer=imported, imported=module):
                cycles.append((module, imported))
    assert not cycles, cycles


@pytest.mark.parametrize("package", ["reference_model", "exudyn_model", "basilisk_model"])
def test_no_module_shadowed_by_the_public_simulate(package):
    """A model package's public ``simulate`` is a function, and no module of the package bears its name (the module
    ``simulate`` used to be shadowed by the function it defined, so ``package.simulate`` meant two things)."""
    import importlib
    import inspect
    import pkgutil

    pkg = importlib.import_module(package)
    assert inspect.isfunction(pkg.simulate)
    assert "simulate" not in {m.name for m in pkgutil.iter_modules(pkg.__path__)}


#: the project's packages, whose modules import one another only by import statements
PACKAGES = ("scenarios", "reference_model", "exudyn_model", "basilisk_model", "comparisons")
_DYNAMIC_IMPORTS = {"importlib.import_module", "import_module", "__import__", "importlib.__import__"}


def _dynamic_imports_of_project_modules(source: str) -> list[int]:
    """Lines of ``source`` that import a module by name at run time (``importlib.import_module``, ``__import__``)
    when the name is one of the project's modules, or not a literal (it could name any module)."""
    import ast

    def dotted(node: ast.AST) -> str:
        if isinstance(node, ast.Attribute):
            return f"{dotted(node.value)}.{node.attr}"
        return node.id if isinstance(node, ast.Name) else ""

    lines = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call) and dotted(node.func) in _DYNAMIC_IMPORTS:
            arg = node.args[0] if node.args else None
            name = arg.value if isinstance(arg, ast.Constant) and isinstance(arg.value, str) else None
            if name is None or name.split(".")[0] in PACKAGES:
                lines.append(node.lineno)
    return lines


def test_no_module_imports_a_project_module_by_name():
    """No module of the project's packages imports one of the project's modules through ``importlib.import_module``
    or ``__import__``: grimp's graph (test_no_import_cycles) cannot see such an import, which once hid a cycle
    between two modules of the reference model. Imports of the project's modules are import statements."""
    found = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            found += [
                f"{path.relative_to(ROOT)}:{line}" for line in _dynamic_imports_of_project_modules(path.read_text())
            ]
    assert not found, found


def test_dynamic_import_check_detects_one():
    """The check is not vacuous: a literal project module, an aliased import_module and a computed name are found;
    a third-party module by literal name is not."""
    source = (
        "import importlib\n"
        "from importlib import import_module\n"
        "a = importlib.import_module('reference_model.simulate')\n"
        "b = import_module('comparisons')\n"
        "c = __import__(name)\n"
        "d = importlib.import_module('exudyn')\n"
    )
    assert _dynamic_imports_of_project_modules(source) == [3, 4, 5]
