"""Cheap checks on the hand-written docstrings, whose numbers and counts drift as the code changes (python-control
has such a test: control/tests/docstrings_test.py). Numbers that are measured belong in benchmarks/results/*.json
and the README's generated sections, not in docstrings; counts of models are derived from the one list."""

from __future__ import annotations

import ast
import functools
import re
from pathlib import Path

from cargo_cosim.fmi.build import MODELS

REPO = Path(__file__).resolve().parents[1]
SOURCES = sorted([*(REPO / "src" / "cargo_cosim").rglob("*.py"), *(REPO / "models").glob("*/*.py")])
TESTS = sorted((REPO / "tests").rglob("*.py"))
WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9}
# "all three FMUs", "the five Python FMUs", "every one of the 3 models", "for the three models"
MODEL_COUNT = re.compile(r"\b(?:all|the|every one of the)\s+(\w+)\s+(?:Python\s+|pythonfmu\s+)?(?:FMUs|models)\b",
                         re.IGNORECASE)
# a duration of a call, a step, a value or a row: a measured speed
DURATION = re.compile(r"\b\d+(?:\.\d+)?\s?(?:us|µs|ns)\b")


@functools.lru_cache(maxsize=None)
def docstrings(path: Path) -> tuple:
    """(line, text) of the module's, classes' and functions' docstrings (each file parsed once per run)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                found.append((body[0].lineno, body[0].value.value))
    return tuple(found)


def findings(paths, pattern: re.Pattern, keep) -> list:
    out = []
    for path in paths:
        for line, text in docstrings(path):
            for m in pattern.finditer(text):
                if keep(m):
                    out.append(f"{path.relative_to(REPO)}:{line + text[:m.start()].count(chr(10))}: {m.group(0)!r}")
    return out


def _wrong_count(m: re.Match) -> bool:
    word = m.group(1).lower()
    n = WORDS.get(word, int(word) if word.isdigit() else None)
    return n is not None and n != len(MODELS)


def test_the_patterns_catch_what_they_must():
    # the review's drift (fmi/build.py said "the three models" with five in MODELS) and a speed in a docstring
    assert len(MODELS) != 3 and _wrong_count(MODEL_COUNT.search("over the three FMUs' sources"))
    assert not _wrong_count(MODEL_COUNT.search(f"all {len(MODELS)} Python FMUs"))
    assert DURATION.search("at 198 / 89 / 43 / 23 us per 1 ms step") and not DURATION.search("a 1 ms step")


def test_no_docstring_names_a_wrong_number_of_models():
    assert findings(SOURCES + TESTS, MODEL_COUNT, _wrong_count) == [], \
        f"cargo_cosim.fmi.build.MODELS has {len(MODELS)} models: say so, or say 'every model'"


def test_no_docstring_quotes_a_measured_speed():
    assert findings(SOURCES, DURATION, lambda m: True) == [], \
        "speeds are measured in benchmarks/ (results in benchmarks/results/*.json, the README's generated tables)"
