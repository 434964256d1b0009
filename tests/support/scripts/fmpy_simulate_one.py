"""FMPy's simulate_fmu on one FMU for 0.1 s; prints the last value of one output (test_fmus_host_environment.py).

argv: the FMU, the output's name (default z). Exit 3 with REFUSED when FMPy raises.
"""

import os
import sys

from fmpy import simulate_fmu

name = sys.argv[2] if len(sys.argv) > 2 else "z"
try:
    result = simulate_fmu(sys.argv[1], stop_time=0.1, output_interval=1e-3, output=[name])
except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exceptions; the test reads the message
    print("REFUSED", exc, flush=True)
    sys.exit(3)
print("Z", repr(float(result[name][-1])), flush=True)
os._exit(0)  # skip interpreter teardown: see tests/fmus/test_fmus_isolation.py (EPILOGUE)
