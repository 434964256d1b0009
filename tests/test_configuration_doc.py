"""docs/configuration.md lists every CARGO_COSIM_* environment variable the code reads, and nothing else."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SOURCES = [*(REPO / "src" / "cargo_cosim").rglob("*.py"), *(REPO / "src" / "cargo_cosim").rglob("*.c"),
           *(REPO / "models").rglob("*.py"), *(REPO / "models").rglob("*.c")]
# os.environ.get("X"), os.environ["X"], os.getenv("X"), getenv("X") (C)
READ = re.compile(r"""(?:environ(?:\.get)?\s*[\[(]|getenv\s*\()\s*["'](CARGO_COSIM_[A-Z0-9_]+)["']""")


def variables_read() -> set:
    return {m.group(1) for path in SOURCES for m in READ.finditer(path.read_text(encoding="utf-8", errors="replace"))}


def variables_documented() -> set:
    text = (REPO / "docs" / "configuration.md").read_text(encoding="utf-8")
    return set(re.findall(r"^\| `(CARGO_COSIM_[A-Z0-9_]+)` \|", text, flags=re.M))


def test_the_scan_finds_the_variables_it_must():
    # a scan that finds nothing would pass the comparison below vacuously
    assert {"CARGO_COSIM_CACHE_DIR", "CARGO_COSIM_NATIVE_LOOP", "CARGO_COSIM_PYTHON",
            "CARGO_COSIM_LIBPYTHON"} <= variables_read()


def test_every_variable_read_is_documented_and_every_documented_one_is_read():
    assert variables_read() == variables_documented()


def test_readme_links_the_table():
    assert "docs/configuration.md" in (REPO / "README.md").read_text(encoding="utf-8")
