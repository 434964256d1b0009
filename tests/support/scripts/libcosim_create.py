"""Create one libcosim slave of an FMU; prints CREATED or REFUSED (test_fmus_host_environment.py).

argv: the FMU."""

import os
import sys

from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimSlave import CosimLocalSlave

log_output_level(CosimLogLevel.ERROR)
slave = CosimLocalSlave(fmu_path=sys.argv[1], instance_name="road")
# libcosimpy does not check for a failed creation (adding the NULL slave segfaults in libcosimc): check here
print("CREATED" if slave.ptr() else "REFUSED", flush=True)
os._exit(0)
