"""The run_ssp figure: flag episodes as drawn, and a title that names what was run."""

from __future__ import annotations

import argparse

import numpy as np

from cargo_cosim.commands.run_ssp import figure_title
from cargo_cosim.report.plots import episode_spans


def test_episodes_start_at_the_first_row_on_and_last_until_the_next_row():
    t = np.arange(8) * 0.5
    flag = np.array([0, 1, 1, 0, 0, 1, 0, 1])
    # rows 1-2 on: 0.5 .. 1.5 s; row 5: 2.5 .. 3.0 s; row 7 (the last): a zero-length episode at 3.5 s
    assert episode_spans(t, flag) == [(0.5, 1.0), (2.5, 0.5), (3.5, 0.0)]
    assert episode_spans(t, np.zeros(8)) == []


def test_title_names_system_parameter_set_variant_and_overrides():
    args = argparse.Namespace(parameter_set="/x/ropes-class-E-60kmh.ssv", variant="literal-eq13",
                              overrides=["road.speed=25"])
    assert figure_title("cargo-securing", args) == ("system cargo-securing, parameter set ropes-class-E-60kmh, "
                                                    "variant literal-eq13, --set road.speed=25")
    bare = argparse.Namespace(parameter_set=None, variant=None, overrides=[])
    assert figure_title("s", bare) == "system s, the SSD's own bindings"


def test_statistics_table_shows_booleans_as_time_on_and_whole_numbers_without_decimals():
    from cargo_cosim.report.summary import OutputStats, format_statistics

    text = format_statistics([
        OutputStats("cargo.z_cargo", "m", -0.001, 0.002, 0.0012345678),
        OutputStats("cargo.overload", None, 0.0, 1.0, (0.25) ** 0.5, "Boolean"),  # true in 25 % of the rows
        OutputStats("cargo.slack", None, 0.0, 0.0, 0.0, "Boolean"),
        OutputStats("counter.n", None, 3.0, 97.0, 50.1, "Integer"),
    ])
    rows = {line.split()[0]: line.split()[1:] for line in text.splitlines()[1:]}
    assert rows["cargo.z_cargo"] == ["m", "-0.001", "0.002", "0.0012346"]
    assert rows["cargo.overload"] == ["false", "true", "on", "25", "%"]
    assert rows["cargo.slack"] == ["false", "false", "on", "0", "%"]
    assert rows["counter.n"] == ["3", "97", "50.1"]
