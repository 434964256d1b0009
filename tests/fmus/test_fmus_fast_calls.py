"""The shim's fast value access (cargo_cosim/fmi/shim/fast_calls.c) against pythonfmu's own path.

fmi2Get/fmi2Set of Real/Integer/Boolean go straight to the model's Python methods unless CARGO_COSIM_FAST_CALLS=0;
the answers, the statuses and the logged messages must be the same either way, also after fmi2Reset (pythonfmu
builds a new Python instance there, which the shim must take instead of the old one).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from support import SCRIPTS

HERE = Path(__file__).resolve().parent
# Two fresh interpreters running the cargo FMU once each (fast calls on, off): ~4 s from a fresh cache.
pytestmark = pytest.mark.slow


def _run(fmu: Path, fast: bool) -> dict:
    env = dict(os.environ, CARGO_COSIM_FAST_CALLS="1" if fast else "0")
    proc = subprocess.run([sys.executable, str(SCRIPTS / "fast_calls_run.py"), str(fmu), str(HERE.parent)],
                          capture_output=True, text=True, timeout=300, env=env)
    line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")), None)
    assert line is not None, proc.stderr[-3000:]
    return json.loads(line[len("RESULT "):])


@pytest.fixture(scope="module")
def both(built_fmus):
    return _run(built_fmus["CargoSecuring"], True), _run(built_fmus["CargoSecuring"], False)


def test_values_statuses_and_messages_are_the_same(both):
    fast, slow = both
    assert fast["taken"] and not slow["taken"]  # the fast path was on, and off
    assert fast["rows"] == slow["rows"]  # bit for bit (JSON of the doubles)
    assert fast["many_arrays"] == slow["many_arrays"] and len(fast["many_arrays"]) == 40
    first = fast["many_arrays"][0]
    assert all(got == first[i:] + first[:i] for i, got in enumerate(fast["many_arrays"]))  # the same values, rotated
    assert fast["set_output"] == slow["set_output"] == 3  # fmi2Error, not fatal
    assert "fmi2SetReal of F_platform" in fast["log"] and fast["log"] == slow["log"]
    assert fast["rows"][0][-1] == 1  # the Integer parameter set before initialization, read back
    # fmi2GetRealStatus(fmi2LastSuccessfulTime) after 5 steps of 1 ms, and after a doStep refused (NaN input)
    assert fast["last_successful_time"] == slow["last_successful_time"] == [0, 5e-3]
    assert fast["nan_step"] == slow["nan_step"] == 3
    assert fast["last_successful_time_after_refusal"] == slow["last_successful_time_after_refusal"] == 5e-3


def test_reset_takes_the_new_instance(both):
    fast, slow = both
    # after fmi2Reset the start values are back (stiffness_model 0) and the new m_cargo is in effect
    assert fast["taken_after_reset"] and not slow["taken_after_reset"]
    assert fast["after_reset"][:2] == [2000.0, 0] and fast["after_reset"] == slow["after_reset"]
    assert fast["after_reset_rows"] == slow["after_reset_rows"]
    assert fast["after_reset_rows"][-1][1] != 0.0  # the new instance moves: the platform is 2 mm up
