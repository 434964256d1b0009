"""A Python host that loaded our FMUs ends with a normal interpreter exit, cleanly (no os._exit).

The bug this guarded against lived in pythonfmu 0.7's export library, which the FMUs no longer contain: it
deleted the control block of its ``static std::shared_ptr<PyState>`` from the atexit list and then, from its
``__attribute__((destructor))``, released it again ("corrupted double-linked list", SIGABRT, in a few percent of
the runs). The FMU's binary now is ours (cargo_cosim/fmi/binary): it has no static C++ objects, no library
destructor, never finalizes the interpreter and hands no C object to Python, so neither an unload (dlclose)
after fmi2FreeInstance nor the interpreter's teardown can reach freed memory of it. Checked here: the linux64
folder holds that one binary, and the process exits with status 0 and nothing on stderr, with the binary
unloaded and kept loaded, under glibc's malloc checks (``MALLOC_CHECK_=3``, ``MALLOC_PERTURB_``: a double free
or a use of freed memory aborts instead of passing silently).
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile

import pytest

from support import SCRIPTS


def _run(mode: str, fmus) -> subprocess.CompletedProcess:
    env = dict(os.environ, MALLOC_CHECK_="3", MALLOC_PERTURB_="165")
    return subprocess.run([sys.executable, str(SCRIPTS / "process_exit.py"), mode, *map(str, fmus)],
                          capture_output=True, text=True, check=False, timeout=180, env=env)


def _check(done: subprocess.CompletedProcess) -> None:
    assert "results written" in done.stdout, done.stderr
    assert done.returncode == 0, f"exit status {done.returncode}:\n{done.stderr}"
    assert done.stderr.strip() == "", done.stderr


linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc checks")


def test_the_linux64_binary_is_ours_alone(built_fmus):
    for model, fmu in built_fmus.items():
        with zipfile.ZipFile(fmu) as zf:
            assert [n for n in zf.namelist() if n.startswith("binaries/linux64/")] == [f"binaries/linux64/{model}.so"]


@linux_only
@pytest.mark.parametrize("mode", ["unload", "keep-loaded"])
def test_normal_interpreter_exit(built_fmus, mode):
    _check(_run(mode, [built_fmus["RoadProfile"]]))


@pytest.mark.slow
@linux_only
def test_every_fmu_in_one_process_exits_cleanly(built_fmus):
    """All five FMUs (five copies of the binary) instantiated, stepped and freed in one process."""
    _check(_run("unload", list(built_fmus.values())))
