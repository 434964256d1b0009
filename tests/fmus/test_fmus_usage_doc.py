"""README.md's section "Using the FMUs in another simulator" is generated from the built FMUs and must be current."""

from __future__ import annotations

import pytest

from cargo_cosim.cargo.usage_doc import current_section, render_usage_section
from cargo_cosim.errors import UserInputError
from cargo_cosim.fmi.build import REPO_DIR


def test_readme_section_matches_the_model_descriptions(built_fmus):
    readme = REPO_DIR / "README.md"
    try:
        committed = current_section(readme)
    except (UserInputError, FileNotFoundError) as exc:
        pytest.skip(f"README.md has no fmu-usage section: {exc}")
    assert committed == render_usage_section(built_fmus), (
        "README.md is out of date: run `cargo-cosim build --readme README.md`")


def test_section_lists_every_variable_with_its_unit(built_fmus):
    from fmpy import read_model_description

    text = render_usage_section(built_fmus)
    for path in built_fmus.values():
        for v in read_model_description(str(path)).modelVariables:
            assert f"| `{v.name}` | {v.causality} | {v.variability} | {v.type} | {v.unit or ''} |" in text
    assert "LD_PRELOAD=$LIBPY PYTHONPATH=$SITE /tmp/ecos simulate --path models/build/RoadProfile.fmu" in text
