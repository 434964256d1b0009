"""The CLI on user mistakes and environment failures: one line on stderr, the right exit code, no traceback, and
nothing the user had is overwritten (issue 16).

Each case runs the real console entry point in a subprocess (the exit code and stderr are what a shell sees,
``os._exit`` included) in a folder holding a file ``keep.csv`` that no case may touch. Exit codes: 2 bad input
(refused before anything runs), 1 a failed run or an environment failure met during it.
"""

from __future__ import annotations

import hashlib
import os
import resource
import signal
import subprocess
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

import pytest

KEEP = "keep.csv"
KEEP_TEXT = '"time","mine"\n0.0,1.0\n'


@dataclass(frozen=True)
class Case:
    """``argv`` ({ssp} = the packed system, {tmp} = the case folder); the expected exit code and a text of the
    one stderr line; ``setup`` prepares files in the case folder; ``limit_bytes`` caps the size of any file the
    process writes (RLIMIT_FSIZE: a full disk seen from inside the process)."""

    id: str
    prog: str
    argv: Sequence[str]
    code: int
    says: str
    setup: Optional[Callable[[Path], None]] = None
    limit_bytes: Optional[int] = None
    env: Optional[dict] = None


def _touch(name: str, text: str = "mine\n") -> Callable[[Path], None]:
    return lambda folder: (folder / name).write_text(text)


def _not_a_zip(folder: Path) -> None:
    (folder / "bad.ssp").write_text("this is not a zip file\n")


def _corrupt_deflate(folder: Path) -> None:
    """A valid zip directory whose SystemStructure.ssd's deflate stream is garbage (zlib.error on reading)."""
    path = folder / "corrupt.ssp"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", "<x/>" * 2000)
    data = bytearray(path.read_bytes())
    start = data.index(b"SystemStructure.ssd") + len(b"SystemStructure.ssd")  # local header's name, then the data
    for i in range(start + 8, start + 60):
        data[i] ^= 0xA5
    path.write_bytes(bytes(data))


def _no_ssd(folder: Path) -> None:
    with zipfile.ZipFile(folder / "empty.ssp", "w") as zf:
        zf.writestr("resources/readme.txt", "no system here\n")


def _a_folder(name: str) -> Callable[[Path], None]:
    return lambda folder: (folder / name).mkdir()


LONG = "x" * 300 + ".csv"
RUN = ("{ssp}", "--stop-time", "0.05")

CASES = [
    Case("missing-system", "run_ssp", ("{tmp}/nosuch.ssp",), 2, "nosuch.ssp: no such file"),
    Case("output-exists", "run_ssp", RUN + ("--output", KEEP), 2, "file exists; not overwriting it (use --force)"),
    Case("plot-exists", "run_ssp", RUN + ("--plot", "mine.png"), 2, "file exists", setup=_touch("mine.png")),
    Case("output-folder-missing", "run_ssp", RUN + ("--output", "nodir/r.csv"), 2, "does not exist"),
    Case("output-is-a-folder", "run_ssp", RUN + ("--output", "adir", "--force"), 2, "is a folder",
         setup=_a_folder("adir")),
    Case("output-not-writable", "run_ssp", RUN + ("--output", "/proc/r.csv"), 2, "--output /proc/r.csv: cannot write"),
    Case("plot-not-writable", "run_ssp", RUN + ("--plot", "/proc/r.png"), 2, "--plot /proc/r.png: cannot write"),
    Case("output-name-too-long", "run_ssp", RUN + ("--output", LONG), 2, "file name too long"),
    Case("plot-format", "run_ssp", RUN + ("--plot", "r.gif"), 2, "unknown figure format"),
    Case("step-tiny", "run_ssp", ("{ssp}", "--stop-time", "0.1", "--step-size", "1e-300"), 2, "step size = 1e-300"),
    Case("step-negative", "run_ssp", ("{ssp}", "--stop-time", "0.1", "--step-size", "-1"), 2, "must be > 0"),
    Case("stop-nan", "run_ssp", ("{ssp}", "--stop-time", "nan"), 2, "must be finite"),
    Case("stop-before-start", "run_ssp", ("{ssp}", "--stop-time", "-1"), 2, "must be > start time"),
    Case("output-interval", "run_ssp", RUN + ("--output-interval", "0.0015"), 2, "whole multiple"),
    Case("parameter-set-unknown", "run_ssp", RUN + ("--parameter-set", "nope"), 2,
         "system.ssp: unknown parameter set 'nope'"),
    Case("parameter-set-file-missing", "run_ssp", RUN + ("--parameter-set", "{tmp}/nope.ssv"), 2, "no such file"),
    Case("variant-unknown", "run_ssp", RUN + ("--variant", "nope"), 2, "system.ssp: unknown variant 'nope'"),
    Case("set-unknown-variable", "run_ssp", RUN + ("--set", "cargo.nosuch=1"), 2, "has no variable 'nosuch'"),
    Case("set-bad-value", "run_ssp", RUN + ("--set", "cargo.m_cargo=heavy"), 2, "not a valid Real value"),
    Case("set-out-of-range", "run_ssp", RUN + ("--set", "cargo.m_cargo=-5"), 2, "cargo.m_cargo = -5.0 is"),
    Case("record-unknown", "run_ssp", RUN + ("--record", "cargo.nosuch"), 2, "cargo.nosuch"),
    Case("extrapolate-input", "run_ssp", RUN + ("--extrapolate-input", "cargo.z_platform=cubic"), 2,
         "expected COMPONENT.VARIABLE=MODE"),
    Case("not-a-zip", "run_ssp", ("{tmp}/bad.ssp",), 2, "not a zip archive", setup=_not_a_zip),
    Case("corrupt-deflate", "run_ssp", ("{tmp}/corrupt.ssp",), 2, "corrupt zip archive", setup=_corrupt_deflate),
    Case("no-ssd-in-archive", "run_ssp", ("{tmp}/empty.ssp",), 2, "SystemStructure.ssd missing",
         setup=_no_ssd),
    Case("fmu-cache-not-writable", "run_ssp", RUN, 2, "(set CARGO_COSIM_CACHE_DIR to a writable folder)",
         env={"CARGO_COSIM_CACHE_DIR": "/proc/no-cache-here"}),
    Case("disk-full-output", "run_ssp", RUN + ("--output", "full.csv"), 1, "File too large", limit_bytes=2000),
    Case("disk-full-plot", "run_ssp", RUN + ("--plot", "full.png"), 1, "File too large", limit_bytes=2000),
    # an FMU's own error, in the one line, attributed to the FMU that logged it (FMPy's logger proxy is global)
    Case("fmu-error-attributed", "run_ssp", RUN + ("--set", "road.profile=1", "--set", "road.n_min=3", "--set",
                                                   "road.n_max=2"), 1,
         "component 'road': fmi2ExitInitializationMode failed (error): road: initialization failed: n_min = 3.0"),
    Case("envelope-out-is-a-file", "cargo-cosim", ("envelope", "{ssp}", "--out", KEEP), 2, KEEP),
    Case("verify-ssp-missing", "cargo-cosim", ("verify", "--ssp", "{tmp}/nosuch.ssp", "--out", "rep"), 2,
         "no such file"),
    Case("verify-out-is-a-file", "cargo-cosim", ("verify", "--ssp", "{ssp}", "--out", KEEP), 2,
         "exists and is not a folder"),
    Case("build-no-compiler", "cargo-cosim", ("build", "--out-dir", "{tmp}/fmus"), 1, "no C compiler",
         env={"CC": "no-such-cc"}),
    Case("build-out-dir-is-a-file", "cargo-cosim", ("build", "--out-dir", KEEP), 2, "is not a folder"),
    Case("build-readme-missing", "cargo-cosim", ("build", "--readme", "{tmp}/NOPE.md"), 2,
         "NOPE.md: no such file"),
    Case("build-models-missing", "cargo-cosim", ("build", "--models", "{tmp}/no-models"), 2,
         "no-models: no such folder"),
    Case("build-readme-with-only", "cargo-cosim", ("build", "--readme", KEEP, "--only", "RoadProfile"), 2,
         "--readme needs every Python FMU"),
]

ENTRY = {
    "run_ssp": "from cargo_cosim.cli import console_run_ssp as main; main()",
    "cargo-cosim": "from cargo_cosim.cli import console_main as main; main()",
}


def _digest(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _limit(nbytes: Optional[int]):
    if nbytes is None:
        return None

    def apply() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG instead
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))

    return apply


def run_entry(prog: str, argv: Sequence[str], cwd: Path, env: Optional[dict] = None,
              limit_bytes: Optional[int] = None, stdout=subprocess.PIPE) -> subprocess.CompletedProcess:
    full_env = dict(os.environ, MPLBACKEND="Agg", **(env or {}))
    return subprocess.run([sys.executable, "-c", ENTRY[prog], *argv], cwd=cwd, env=full_env, stdout=stdout,
                          stderr=subprocess.PIPE, text=True, timeout=300, preexec_fn=_limit(limit_bytes))


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_one_line_with_its_exit_code(case, system_ssp, tmp_path, tmp_path_factory):
    folder = tmp_path
    (folder / KEEP).write_text(KEEP_TEXT)
    if case.setup:
        case.setup(folder)
    before = _digest(folder)
    argv = [a.format(ssp=system_ssp, tmp=folder) for a in case.argv]
    env = dict({"CARGO_COSIM_CACHE_DIR": str(tmp_path_factory.getbasetemp() / "cli-cache")}, **(case.env or {}))
    if case.limit_bytes is not None and case.prog == "run_ssp":
        # the file-size limit is for the --output file: unpack the system's FMUs into the cache beforehand (an
        # earlier case of the same worker may or may not have done it; alone, the unpack would hit the limit)
        warm = run_entry("run_ssp", [argv[0], "--stop-time", "0.001", "--quiet"], folder, env=env)
        assert warm.returncode == 0, warm.stderr
    done = run_entry(case.prog, argv, folder, env=env, limit_bytes=case.limit_bytes)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == case.code, done.stderr
    assert "Traceback" not in done.stderr and "Traceback" not in done.stdout
    assert len(lines) == 1, done.stderr
    assert case.says in lines[0], lines[0]
    after = _digest(folder)
    assert {name: after.get(name) for name in before} == before  # nothing the user had changed or vanished


def test_count_of_cases():
    assert len(CASES) >= 25  # issue 16: a table of at least 25 bad inputs and environment failures


def test_closed_stdout_is_one_line_not_a_traceback(system_ssp, tmp_path, tmp_path_factory):
    """``run_ssp ... | head -1``: the reader goes away before the summary is printed."""
    env = dict(os.environ, MPLBACKEND="Agg", CARGO_COSIM_CACHE_DIR=str(tmp_path_factory.getbasetemp() / "cli-cache"))
    command = (f"{sys.executable} -c '{ENTRY['run_ssp']}' {system_ssp} --stop-time 0.2 --output r.csv "
               "| head -c 10 > /dev/null; echo \"rc=${PIPESTATUS[0]}\" >&2")
    done = subprocess.run(["bash", "-c", command], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert "Traceback" not in done.stderr, done.stderr
    assert lines[-1] in ("rc=0", "rc=1"), done.stderr  # 1 when the pipe broke while we printed, else 0
    if lines[-1] == "rc=1":
        assert len(lines) == 2 and "broken pipe" in lines[0], done.stderr
    assert (tmp_path / "r.csv").read_text().startswith('"time"')  # the results were written before the summary
