"""The tests' own structure: shared code in the tests/support package, no test module importing another, and no
multi-line Python hidden in a string run by ``python -c`` (such scripts live in tests/support/scripts/, where ruff
lints them)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

TESTS = Path(__file__).resolve().parent
SUPPORT = TESTS / "support"
MODULES = sorted(p for p in TESTS.rglob("*.py") if "__pycache__" not in p.parts)


def _is_test_module(path: Path) -> bool:
    return path.name.startswith("test_") or path.name == "conftest.py"


def _imported(tree: ast.AST) -> set:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


def test_the_scan_sees_the_tests():
    assert len([p for p in MODULES if p.name.startswith("test_")]) > 50
    assert (SUPPORT / "__init__.py").is_file()


def test_every_helper_module_is_in_tests_support():
    helpers = [p.relative_to(TESTS) for p in MODULES if not _is_test_module(p) and SUPPORT not in p.parents]
    assert helpers == [], "move these into tests/support/ (and import them as support.<name>)"


def test_no_module_imports_a_test_module():
    # a top-level name a module could import by sys.path tricks: any module of tests/ (support's modules are
    # imported as support.<name>, whose top-level name is the package)
    local = {p.stem for p in MODULES if p.name != "__init__.py"}
    offenders = []
    for path in MODULES:
        for name in _imported(ast.parse(path.read_text(encoding="utf-8"))):
            if name.split(".")[0] in local:
                offenders.append(f"{path.relative_to(TESTS)} imports {name}")
    assert offenders == []


def _module_strings(tree: ast.Module) -> dict:
    """Module-level ``NAME = "..."`` and ``NAME = {key: "...", ...}``: name -> the strings."""
    out = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            value = node.value
            if isinstance(value, ast.Constant) and isinstance(value.value, str):
                out[node.targets[0].id] = [value.value]
            elif isinstance(value, ast.Dict) and all(isinstance(v, ast.Constant) for v in value.values):
                out[node.targets[0].id] = [v.value for v in value.values]
    return out


def _inline_scripts(path: Path) -> list:
    """The arguments after ``"-c"`` in ``[sys.executable, ..., "-c", ...]`` lists (subprocess.run/Popen): fine
    only when each is visibly one line of Python (an entry-point call)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    strings = _module_strings(tree)
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.List):
            continue
        items = node.elts
        runs_python = bool(items) and ast.unparse(items[0]) == "sys.executable"
        for i, item in enumerate(items[:-1] if runs_python else ()):
            if not (isinstance(item, ast.Constant) and item.value == "-c"):
                continue
            arg = items[i + 1]
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                texts = [arg.value]
            elif isinstance(arg, ast.Name) and arg.id in strings:
                texts = strings[arg.id]
            elif isinstance(arg, ast.Subscript) and isinstance(arg.value, ast.Name) and arg.value.id in strings:
                texts = strings[arg.value.id]
            else:
                texts = [None]  # built at run time: cannot be linted
            found.append((f"{path.relative_to(TESTS)}:{arg.lineno}", texts))
    return found


def test_scripts_run_in_a_subprocess_are_files():
    scripts = [s for p in MODULES for s in _inline_scripts(p)]
    assert scripts, "the scan found no `-c` at all: it no longer sees the one-line entry-point calls"
    offenders = [where for where, texts in scripts if any(t is None or "\n" in t.strip() for t in texts)]
    assert offenders == [], "put these scripts into tests/support/scripts/ and run them by path"


def test_every_script_the_tests_name_exists():
    named = {m.group(1) for p in MODULES if p != Path(__file__).resolve()
             for m in re.finditer(r'SCRIPTS / "(\w+\.py)"', p.read_text(encoding="utf-8"))}
    assert named, "no test runs a script of tests/support/scripts/"
    assert sorted(n for n in named if not (SUPPORT / "scripts" / n).is_file()) == []
