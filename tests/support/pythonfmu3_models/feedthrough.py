"""Feedthrough: every variable type the pythonfmu3 exporter offers, each input copied to its output (direct
feedthrough: an output reads its input at the moment it is read, as the Modelica Reference FMU Feedthrough's
outputs do), scalars and numeric arrays.

Scalars: Float64, Int32, Int64, UInt64, Boolean and String (pythonfmu3 0.3.4's Enumeration cannot be read
or written: enumeration_feedthrough.py); arrays: Float64[3], Int32[2], Int64[2],
UInt64[2], Boolean[2] (pythonfmu3 0.3.4 writes no String or Enumeration arrays). Written for cargo-cosim's
cross-tool tests (tests/master/test_master_pythonfmu3.py); built by ``python -m pythonfmu3 build``.
"""

import numpy as np
from pythonfmu3 import (
    Boolean,
    Dimension,
    Float64,
    Fmi3Causality,
    Fmi3Slave,
    Fmi3Variability,
    Int32,
    Int64,
    String,
    UInt64,
)

SCALARS = (("float64", Float64, 0.5), ("int32", Int32, -7), ("int64", Int64, 2**53 + 1),
           ("uint64", UInt64, 2**63 + 5), ("boolean", Boolean, True), ("string", String, "start"))
ARRAYS = (("float64_array", Float64, np.array([0.25, -1.5, 3.0])), ("int32_array", Int32, np.array([1, -2])),
          ("int64_array", Int64, np.array([-(2**62), 2**53 + 3], dtype=np.int64)),
          ("uint64_array", UInt64, np.array([2**53 + 1, 7], dtype=np.uint64)),
          ("boolean_array", Boolean, np.array([True, False])))


class Feedthrough(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.author = "cargo-cosim tests"
        self.description = "every pythonfmu3 type and numeric arrays, inputs copied to outputs"
        self.time = 0.0  # FMI 3.0 requires the independent variable
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, description="simulation time"))
        for name, kind, start in SCALARS:
            setattr(self, f"{name}_in", start)
            self.register_variable(kind(f"{name}_in", causality=Fmi3Causality.input, description=f"{name} input"))
            self.register_variable(kind(f"{name}_out", causality=Fmi3Causality.output, description=f"{name} output",
                                        getter=self._reader(f"{name}_in")))
        for name, kind, start in ARRAYS:
            size = str(start.size)
            setattr(self, f"{name}_in", start.copy())
            self.register_variable(kind(f"{name}_in", causality=Fmi3Causality.input, description=f"{name} input",
                                        dimensions=[Dimension(start=size)], setter=self._array_writer(f"{name}_in")))
            self.register_variable(kind(f"{name}_out", causality=Fmi3Causality.output,
                                        description=f"{name} output", dimensions=[Dimension(start=size)],
                                        getter=self._array_reader(f"{name}_in")))

    def _reader(self, attribute):
        return lambda: getattr(self, attribute)

    def _array_writer(self, attribute):
        # pythonfmu3 0.3.4's default array setter calls np.reshape(..., newshape=...), which NumPy 2.4 removed
        # (array_input.py keeps the default for the strict xfail that documents it)
        def write(values):
            old = getattr(self, attribute)
            setattr(self, attribute, np.asarray(values, dtype=old.dtype).reshape(old.shape))
        return write

    def _array_reader(self, attribute):
        return lambda: getattr(self, attribute).flatten().tolist()

    def do_step(self, current_time, step_size):
        self.time = current_time + step_size
        return True
