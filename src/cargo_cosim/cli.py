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
import sys
from typing import Callable, Optional, Sequence

from .errors import ParameterError, RunInterrupted, SimulationError, UserInputError
from .physics.errors import MonolithicSolveError

# subcommand -> (module under cargo_cosim.commands, one-line help)
SUBCOMMANDS = {
    "paper-check": ("paper_check", "print every number of the paper that the models compute, ours beside it"),
    "build": ("build", "build the FMUs into fmus/build and pack ssp/build/system.ssp"),
    "run": ("run_ssp", "run an SSP system (same as the run_ssp command)"),
    "verify": ("verify", "run the cross-tool verification and write a report"),
    "envelope": ("envelope", "sweep speeds x road classes on Dask and map the safe-speed envelope"),
    "cache": ("cache", "show the runtime cache (unpacked archives and FMUs); --clear empties it"),
}

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


def _load(module_name: str):
    return importlib.import_module(f"cargo_cosim.commands.{module_name}")


def _guarded(func: Callable[[], int], prog: str) -> int:
    """Run ``func``; map our errors to a one-line message and an exit code (no traceback for user mistakes)."""
    try:
        return int(func())
    except (UserInputError, ParameterError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (SimulationError, MonolithicSolveError) as exc:  # a run (co-simulation or the reference ODE) failed
        print(f"{prog}: simulation failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except RunInterrupted as exc:  # a run stopped cleanly by SIGINT/SIGTERM (its FMUs freed, its rows kept)
        print(f"{prog}: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``cargo-cosim``: dispatch to a subcommand."""
    parser = argparse.ArgumentParser(prog="cargo-cosim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    argv = list(sys.argv[1:] if argv is None else argv)
    # Only the chosen subcommand's module is imported: build the parser for it alone.
    chosen = next((a for a in argv if not a.startswith("-")), None)
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_text)
        if name == chosen:
            _load(module_name).add_arguments(p)
    args = parser.parse_args(argv)
    module = _load(SUBCOMMANDS[args.command][0])
    return _guarded(lambda: module.run(args), f"cargo-cosim {args.command}")


def run_ssp_main(argv: Optional[Sequence[str]] = None) -> int:
    """``run_ssp PATH ...``: run an SSP system."""
    module = _load("run_ssp")
    parser = argparse.ArgumentParser(prog="run_ssp", description="Run an SSP system of FMI 2.0 co-simulation FMUs.")
    module.add_arguments(parser)
    args = parser.parse_args(argv)
    return _guarded(lambda: module.run(args), "run_ssp")


def _exit_without_teardown(code: int) -> None:
    """Flush and end the process with ``code``, skipping the interpreter's teardown.

    Teardown after pythonfmu FMUs were loaded (the FMUs embed into this interpreter and are freed by the master
    before) has now and then aborted with "corrupted double-linked list" (SIGABRT), always after every result had
    been written; the user would see exit status -6 for a run that succeeded. The cause, a use after free in
    pythonfmu's library at exit(), is worked around in the FMU's status shim (6. in its header comment; test:
    tests/fmus/test_fmus_process_exit.py), so a normal exit is clean; skipping teardown stays as a guard for
    FMUs built before that fix. Everything this process opened is closed before main() returns (try/finally in
    every command), so nothing is lost by skipping teardown.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def console_main() -> None:
    """Console script ``cargo-cosim``."""
    _exit_without_teardown(main())


def console_run_ssp() -> None:
    """Console script ``run_ssp``."""
    _exit_without_teardown(run_ssp_main())


if __name__ == "__main__":  # pragma: no cover
    console_main()
