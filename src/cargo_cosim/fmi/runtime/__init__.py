"""The part of the FMU authoring layer that runs inside every FMU (bundled into its resources).

Imports only pythonfmu, the standard library and, relatively, the physics (``physics.errors``, the declarations
on the parameter dataclasses; ``securing`` the securing physics); never ``cargo_cosim`` by name, because the build
copies this package under the FMU's unique package name. ``declare`` registers parameters from the physics
dataclasses; ``securing`` holds what both cargo FMUs declare.
"""

from .slave import CargoSlave
from .units import UNITS

__all__ = ["CargoSlave", "UNITS"]
