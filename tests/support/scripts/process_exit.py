"""FMUs loaded, stepped and (optionally) unloaded, then a normal interpreter exit (test_fmus_process_exit.py)."""

import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

unload = sys.argv[1] == "unload"
for path in sys.argv[2:]:
    md = read_model_description(path)
    folder = extract(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="exit")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 1e-3)
    s.terminate()
    if unload:
        s.freeInstance()                    # fmi2FreeInstance and dlclose of the FMU's binary
    else:
        s.fmi2FreeInstance(s.component)     # the binary stays loaded until the process exits
    shutil.rmtree(folder, ignore_errors=True)
print("results written", flush=True)
# no os._exit: the interpreter and the C runtime tear down normally
