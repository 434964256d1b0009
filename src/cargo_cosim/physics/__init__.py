"""Pure physics of the vehicle-cargo securing system (numpy/scipy only: no FMI, no I/O).

Modules: ``road`` (sine and ISO 8608 profiles, PSD estimate), ``suspension`` (quarter vehicle, exact discrete
step), ``securing`` (6-SPS geometry, ropes, EN 12195-1, cargo vertical step), ``reference`` (3-DOF frequency
response and monolithic solution). This package is bundled into every FMU, so it must import nothing outside
itself but numpy and scipy.
"""

from .errors import ParameterError

__all__ = ["ParameterError"]
