"""FMPy's ``simulate_fmu`` on an FMI 3.0 FMU whose arrays are sized by structural parameters: the independent
reference of ``tests/master/test_master_fmi3_structural.py``.

``simulate_fmu`` sets start values in the Instantiated state only and takes array sizes from the modelDescription
(the structural parameters' start values). So the structural parameters are set here on an instance of FMPy's
own ``FMU3Slave``, between ``enterConfigurationMode`` and ``exitConfigurationMode`` (FMI 3.0.2 section 3.2.1,
Configuration Mode), and that instance is handed to ``simulate_fmu`` with a model description whose arrays have
the sizes the structural parameters now give (FMI 3.0: ``<Dimension valueReference>`` is the value of the
parameter it names); everything else (start values, stepping, recording) is FMPy's.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Mapping, Sequence

from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave


def fmpy_with_structure(fmu: Path, structural: Mapping[str, int], start_values: Mapping[str, Any],
                        stop_time_s: float, step_s: float, output: Sequence[str]) -> Any:
    """The result of ``simulate_fmu`` (a numpy record array, one field per ``output``) with the integer
    structural parameters ``structural`` applied in Configuration Mode and ``start_values`` set after."""
    md = read_model_description(str(fmu))
    unzipped = extract(str(fmu))
    by_name: Dict[str, Any] = {v.name: v for v in md.modelVariables}
    for variable in md.modelVariables:  # the applied sizes, as the FMU has them after Configuration Mode
        if variable.dimensions:
            variable.shape = tuple(int(structural.get(d.variable.name, d.variable.start)) if d.variable is not None
                                   else int(d.start) for d in variable.dimensions)
    slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="reference")
    slave.instantiate()
    slave.enterConfigurationMode()
    setters = {"Int32": slave.setInt32, "UInt32": slave.setUInt32, "Int64": slave.setInt64,
               "UInt64": slave.setUInt64}  # the integer types a size can have
    for name, value in structural.items():
        setters[by_name[name].type]([by_name[name].valueReference], [value])
    slave.exitConfigurationMode()
    try:
        return simulate_fmu(unzipped, model_description=md, fmu_instance=slave, start_time=0.0,
                            stop_time=stop_time_s, output_interval=step_s, start_values=dict(start_values),
                            output=list(output))
    finally:
        slave.freeInstance()
