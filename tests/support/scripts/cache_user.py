"""A process that uses an unpacked FMU of the cache while another clears or evicts it (test_cache_and_fmu_limits.py).

argv: the FMU, the pause in s."""

import sys
import time
from pathlib import Path

from cargo_cosim.master.fmu_cache import unpacked_fmu

folder = unpacked_fmu(Path(sys.argv[1]))
print("using", flush=True)
time.sleep(float(sys.argv[2]))  # the injected pause: a clear/evict in another process runs now
print("still there" if (folder / "modelDescription.xml").is_file() else "gone", flush=True)
