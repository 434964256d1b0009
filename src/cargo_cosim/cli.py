"""Command-line entry points: ``cargo-cosim <subcommand>`` and ``run_ssp``.

Each subcommand lives in ``cargo_cosim.commands.<name>`` as ``add_arguments(parser)`` and ``run(args) -> int``,
imported only when used so that ``cargo-cosim paper-check`` does not pay for FMPy or matplotlib. This module turns
errors into one line on stderr and an exit code: 0 success, 1 the simulation (or a check) failed, 2 bad input,
130/143 interrupted by SIGINT/SIGTERM.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from typing import Callable, Optional, Sequence

from .errors import FmuBuildError, ParameterError, RunInterrupted, SimulationError, UserInputError
from .physics.errors import MonolithicSolveError

# subcommand -> (module under cargo_cosim.commands, one-line help)
SUBCOMMANDS = {
    "paper-check": ("paper_check", "print every number of the paper that the models compute, ours beside it"),
    "build": ("build", "build the FMUs into models/build and pack ssp/build/system.ssp"),
    "run": ("run_ssp", "run an SSP system (same as the run_ssp command)"),
    "verify": ("verify", "run the cross-tool verification and write a report"),
    "envelope": ("envelope", "sweep speeds x road classes on Dask and map the safe-speed envelope"),
    "cache": ("cache", "show the runtime cache (unpacked archives and FMUs); --clear empties it"),
    "doctor": ("doctor", "check that this machine has what every command needs, and how to get what is missing"),
}

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


def _load(module_name: str):
    return importlib.import_module(f"cargo_cosim.commands.{module_name}")


def _guarded(func: Callable[[], int], prog: str) -> int:
    """Run ``func``; map every failure to one line on stderr and an exit code, never a traceback.

    Our own errors name what went wrong; an OSError (disk full, permission, a file name too long) names the file
    and the system's reason; a closed stdout (``run_ssp ... | head``) is said in one line, after the files were
    written. Anything else is a bug: one line asking for a report (``CARGO_COSIM_DEBUG=1`` shows the traceback
    for the one fixing it).
    """
    try:
        return int(func())
    except (UserInputError, ParameterError) as exc:
        return _fail(prog, f"error: {exc}", EXIT_BAD_INPUT)
    except (SimulationError, MonolithicSolveError) as exc:  # a run (co-simulation or the reference ODE) failed
        return _fail(prog, f"simulation failed: {exc}", EXIT_FAILED)
    except FmuBuildError as exc:
        return _fail(prog, f"build failed: {_one_line(str(exc))}", EXIT_FAILED)
    except RunInterrupted as exc:  # a run stopped cleanly by SIGINT/SIGTERM (its FMUs freed, its rows kept)
        return _fail(prog, str(exc), exc.exit_code)
    except KeyboardInterrupt:
        return _fail(prog, "interrupted", 130)
    except BrokenPipeError:
        # the reader of stdout went away (e.g. `| head`): files are already written, nothing more to show
        _silence_stdout()
        return _fail(prog, "stdout was closed before the summary was printed (broken pipe)", EXIT_FAILED)
    except OSError as exc:
        where = f" {exc.filename}" if exc.filename else ""
        return _fail(prog, f"error:{where}: {exc.strerror or exc}", EXIT_FAILED)
    except MemoryError:
        return _fail(prog, "out of memory (shorten the run, record fewer variables or use --output-interval)",
                     EXIT_FAILED)
    except Exception as exc:  # last line of defence: a bug must not look like a crash dump
        if os.environ.get("CARGO_COSIM_DEBUG") == "1":
            raise
        return _fail(prog, f"internal error: {type(exc).__name__}: {_one_line(str(exc))} (a bug in cargo-cosim: "
                     "please report it with the command line; CARGO_COSIM_DEBUG=1 shows the traceback)", EXIT_FAILED)


def _one_line(text: str) -> str:
    return " | ".join(line.strip() for line in text.strip().splitlines() if line.strip())


def _fail(prog: str, message: str, code: int) -> int:
    try:
        print(f"{prog}: {message}", file=sys.stderr)
    except (BrokenPipeError, OSError):  # stderr gone too: the exit code still tells
        pass
    return code


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the final flush does not raise again on the closed pipe."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


DESCRIPTION = ("Cargo securing on trucks as FMI co-simulation: build the FMUs and the SSP system, run it, verify it "
               "against analytical, monolithic and third-party results, and map the safe-speed envelope.")
EPILOG = "exit codes: 0 done, 1 the run or a check failed, 2 bad input, 130/143 interrupted (SIGINT/SIGTERM)"


def _plain(text: str) -> str:
    """Docstring text as a terminal shows it: reST ``literals`` and :role:`targets` without their markup."""
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", text)
    return text.replace("``", "`")


def _command_description(module) -> str:
    """The help page's description: the command module's docstring, first paragraph, as plain text."""
    doc = (module.__doc__ or "").strip()
    return _plain(doc.split("\n\n", 1)[0].replace("\n", " "))


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``cargo-cosim``: dispatch to a subcommand."""
    parser = argparse.ArgumentParser(prog="cargo-cosim", description=DESCRIPTION, epilog=EPILOG)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    argv = list(sys.argv[1:] if argv is None else argv)
    # Only the chosen subcommand's module is imported: build the parser for it alone.
    chosen = next((a for a in argv if not a.startswith("-")), None)
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        if name == chosen:
            module = _load(module_name)
            p = sub.add_parser(name, help=help_text, description=_command_description(module), epilog=EPILOG)
            module.add_arguments(p)
        else:
            sub.add_parser(name, help=help_text)
    args = parser.parse_args(argv)
    module = _load(SUBCOMMANDS[args.command][0])
    return _guarded(lambda: module.run(args), f"cargo-cosim {args.command}")


def run_ssp_main(argv: Optional[Sequence[str]] = None) -> int:
    """``run_ssp PATH ...``: run an SSP system."""
    module = _load("run_ssp")
    parser = argparse.ArgumentParser(prog="run_ssp", description=_command_description(module), epilog=EPILOG)
    module.add_arguments(parser)
    args = parser.parse_args(argv)
    return _guarded(lambda: module.run(args), "run_ssp")


def _exit_without_teardown(code: int, prog: str) -> None:
    """Flush and end the process with ``code``, skipping the interpreter's teardown.

    Teardown after FMUs built with pythonfmu's binary were loaded (the FMUs embed into this interpreter and are
    freed by the master before) has now and then aborted with "corrupted double-linked list" (SIGABRT), always
    after every result had been written; the user would see exit status -6 for a run that succeeded. The cause,
    a use after free in pythonfmu's library at exit(), is gone with the FMUs' own binary (cargo_cosim/fmi/binary;
    test: tests/fmus/test_fmus_process_exit.py), so a normal exit is clean; skipping teardown stays as a guard
    for FMUs built before, and for third-party FMUs. Everything this process opened is closed before main()
    returns (try/finally in every command), so nothing is lost by skipping teardown.
    """
    try:
        sys.stdout.flush()
    except (BrokenPipeError, OSError, ValueError):  # the reader went away with the summary still buffered
        _silence_stdout()
        code = _fail(prog, "stdout was closed before the summary was printed (broken pipe)", EXIT_FAILED) \
            if code == EXIT_OK else code
    try:
        sys.stderr.flush()
    except (OSError, ValueError):
        pass
    os._exit(code)


def console_main() -> None:
    """Console script ``cargo-cosim``."""
    _exit_without_teardown(main(), "cargo-cosim")


def console_run_ssp() -> None:
    """Console script ``run_ssp``."""
    _exit_without_teardown(run_ssp_main(), "run_ssp")


if __name__ == "__main__":  # pragma: no cover
    console_main()
