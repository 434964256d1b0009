"""README's Quick start and CI agree: CI runs the README's test command word for word, in a plain venv."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def quick_start_commands() -> list:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    return [block.strip() for block in re.findall(r"```sh\n(.*?)```", section, flags=re.S)]


def test_quick_start_has_the_main_job_and_the_test_command():
    main_job, tests = quick_start_commands()
    assert main_job.startswith("python3 -m pip install") and "cargo-cosim build" in main_job and "run_ssp" in main_job
    assert tests.startswith("python3 -m pip install") and "pytest" in tests


def test_ci_runs_the_readme_test_command_in_a_plain_venv():
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    _, tests = quick_start_commands()
    assert tests in ci
    assert "python3 -m venv" in ci and "--system-site-packages" not in ci
    # the venv is activated before the README's command, so its `python3` is the venv's
    assert ci.index(". .ci-venv/bin/activate") < ci.index(tests)


def test_readme_names_no_path_of_one_machine():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    assert not re.search(r"/root/|/home/[a-z]|/tmp/tmp|\.pyenv/", text)
