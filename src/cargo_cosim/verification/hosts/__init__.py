"""Third-party co-simulation hosts run on our SSP files: libcosim, ecos (CLI and library), FMPy's simulate_ssp.

Each adapter takes a :class:`HostRequest` and returns a :class:`HostRun` (series on the grid t_k = t0 + k h,
keyed ``component.variable``); :func:`run_isolated` runs any of them in a child process. The exact invocation
and the quirks each adapter works around are in the adapter's module docstring and in ``HostRun.invocation`` /
``HostRun.notes``.
"""

from .base import HostError, HostRequest, HostRun, HostUnavailable
from .ecos_host import CSV_RESOLUTION, host_environment, libpython_path, run_ecos_cli, run_ecos_library
from .fmpy_host import run_fmpy_ssp
from .isolated import run_isolated
from .libcosim_host import run_libcosim

__all__ = [
    "CSV_RESOLUTION",
    "HostError",
    "HostRequest",
    "HostRun",
    "HostUnavailable",
    "host_environment",
    "libpython_path",
    "run_ecos_cli",
    "run_ecos_library",
    "run_fmpy_ssp",
    "run_isolated",
    "run_libcosim",
]
