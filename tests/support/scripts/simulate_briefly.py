"""Simulate an .ssp for 10 ms in a fresh interpreter; prints ``native.available() | loop backend | error``
(test_native_loop.py: the environment switch is read when the native backend is first asked for).

argv: the .ssp.
"""

import os
import sys

from cargo_cosim.master import SimulationSettings, native, simulate
from cargo_cosim.ssp import load_system

loops = []  # the stepping loop the engine compiled (on_loop): which backend runs it
r = simulate(load_system(sys.argv[1]), SimulationSettings(stop_time_s=0.01, step_size_s=1e-3), on_loop=loops.append)
print(native.available(), "|", loops[0].backend.value, "|", r.error)
sys.stdout.flush()
os._exit(0)
