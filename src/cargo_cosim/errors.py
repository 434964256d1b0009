"""The project's error hierarchy, in one place.

Every error a user can cause is a :class:`UserInputError` (CLI exit code 2); a simulation that fails midway is a
:class:`SimulationError` (exit code 1). Messages name the file, element, variable, value and what was expected;
the CLI prints them on one line, without a traceback.
"""

from __future__ import annotations

from .physics.errors import ParameterError


class CargoCosimError(Exception):
    """Base of all errors raised on purpose by cargo-cosim."""


class UserInputError(CargoCosimError):
    """Bad input from the user (file, option, parameter). The CLI exits with code 2."""


class SspError(UserInputError, ValueError):
    """An SSP file (.ssp, .ssd, .ssv, .ssm) is missing, unsafe, malformed, schema-invalid or inconsistent."""


class SspArchiveError(SspError):
    """An .ssp archive is not a zip, lacks SystemStructure.ssd, or is unsafe (path escape, links, zip bomb)."""


class SspSchemaError(SspError):
    """An SSP XML file is malformed or does not validate against the SSP schema."""


class SspConnectionError(SspError):
    """A connection does not fit the components' model descriptions (unknown variable, causality, type)."""

    problems: tuple[str, ...] = ()  # every problem found, one line each (the message joins them)


class OptionError(UserInputError, ValueError):
    """A command-line option is invalid (unknown variable in --set, value that does not parse, ...)."""


class FmuBuildError(CargoCosimError):
    """Building an FMU failed."""


class SimulationError(CargoCosimError, RuntimeError):
    """The co-simulation failed midway (an FMU returned error/discard, an algebraic loop did not settle)."""


class RunInterrupted(CargoCosimError):
    """A run was stopped by a signal (SIGINT, SIGTERM); ``exit_code`` is the shell's 128 + signal number."""

    def __init__(self, message: str, exit_code: int = 130) -> None:
        super().__init__(message)
        self.exit_code = exit_code


__all__ = [
    "RunInterrupted",
    "CargoCosimError",
    "UserInputError",
    "ParameterError",
    "SspError",
    "SspArchiveError",
    "SspSchemaError",
    "SspConnectionError",
    "OptionError",
    "FmuBuildError",
    "SimulationError",
]
