"""A Python host that loaded our FMUs ends with a normal interpreter exit, cleanly (no os._exit).

The bug this guards against (fixed in the status shim, see 6. in its header comment): pythonfmu 0.7's library
deletes the control block of its ``static std::shared_ptr<PyState>`` from the atexit list and then, from its
``__attribute__((destructor))`` (run later by ``_dl_fini``), assigns ``nullptr`` to the destroyed shared_ptr,
which decrements a counter inside the freed block and frees it again if that word reads 1. What the stray
decrement hits depends on the heap (the observed symptom: "corrupted double-linked list", SIGABRT, in a few
percent of the runs), so counting aborts would be a flaky test. Instead the subprocess runs with a tiny
``LD_PRELOAD`` library that replaces ``operator delete(void*, size_t)`` for 128-byte blocks deleted by
``libpythonfmu-export.so``: the block is kept (never freed) and turned into a trap (use count 1, a fake vtable
whose every entry exits the process with status 86). Releasing such a block again, as the unpatched teardown
does, then ends the process with 86, every time; a clean teardown never touches it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from support import SCRIPTS

TRAP_STATUS = 86

TRAP_SOURCE = r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void released_again(void *self) {
    static const char text[] = "TRAP: libpythonfmu-export.so released a shared_ptr control block it had deleted\n";
    (void)self;
    if (write(2, text, sizeof text - 1) < 0) {}
    _exit(86);
}

static void (*trap_vtable[8])(void *);

static int in_pythonfmu(const void *address) {
    Dl_info info;
    return address && dladdr(address, &info) && info.dli_fname && strstr(info.dli_fname, "libpythonfmu-export.so");
}

/* operator delete(void*, unsigned long); the control block's _M_destroy reaches it by a tail call, so it is
 * recognised by its vtable (in pythonfmu's library), not by the caller */
void _ZdlPvm(void *p, unsigned long size) {
    if (p && size == 128 && in_pythonfmu(*(void **)p)) {
        for (int i = 0; i < 8; i++) trap_vtable[i] = released_again;
        ((void **)p)[0] = (void *)trap_vtable; /* _Sp_counted_base: vptr, use count, weak count */
        ((int *)p)[2] = 1;
        ((int *)p)[3] = 1;
        return;
    }
    free(p);
}
"""


@pytest.fixture(scope="module")
def trap_library(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("exit_trap")
    source, library = folder / "trap.c", folder / "libtrap.so"
    source.write_text(TRAP_SOURCE)
    cc = os.environ.get("CC", "cc")
    done = subprocess.run([cc, "-O1", "-shared", "-fPIC", "-o", str(library), str(source), "-ldl"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return library


def _run(mode: str, fmus, preload: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, LD_PRELOAD=str(preload))
    return subprocess.run([sys.executable, str(SCRIPTS / "process_exit.py"), mode, *map(str, fmus)],
                          capture_output=True, text=True, timeout=180, env=env)


def _check(done: subprocess.CompletedProcess) -> None:
    assert "results written" in done.stdout, done.stderr
    assert done.returncode != TRAP_STATUS, f"teardown released a freed PyState control block:\n{done.stderr}"
    assert done.returncode == 0, f"exit status {done.returncode}:\n{done.stderr}"


linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="LD_PRELOAD, glibc's exit order")


@linux_only
@pytest.mark.parametrize("mode", ["unload", "keep-loaded"])
def test_normal_interpreter_exit_releases_pythonfmu_state_once(built_fmus, trap_library, mode):
    _check(_run(mode, [built_fmus["RoadProfile"]], trap_library))


@pytest.mark.slow
@linux_only
def test_every_fmu_in_one_process_exits_cleanly(built_fmus, trap_library):
    """All five FMUs (five copies of pythonfmu's library) instantiated, stepped and freed in one process."""
    _check(_run("unload", list(built_fmus.values()), trap_library))
