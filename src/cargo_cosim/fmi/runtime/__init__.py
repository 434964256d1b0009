"""The part of the FMU authoring layer that runs inside every FMU (bundled into its resources).

Imports only pythonfmu, the standard library and, relatively, ``physics.errors``; never ``cargo_cosim`` by
name, because the build copies this package under the FMU's unique package name.
"""

from .slave import CargoSlave
from .units import UNITS

__all__ = ["CargoSlave", "UNITS"]
