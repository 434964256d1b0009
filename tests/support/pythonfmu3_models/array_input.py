"""ArrayInput: a Float64[2] input summed into a Float64 output, with pythonfmu3's default array setter, which
calls ``np.reshape(v, newshape=...)``; NumPy 2.4 removed ``newshape``, so every fmi3SetFloat64 of the array fails
(fmi3Fatal). Kept for the strict xfail that documents it (tests/master/test_master_pythonfmu3.py); the other models
pass their own setter.
"""

import numpy as np
from pythonfmu3 import Dimension, Float64, Fmi3Causality, Fmi3Slave, Fmi3Variability


class ArrayInput(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = "u[1] + u[2], the array input set through pythonfmu3's default setter"
        self.time = 0.0
        self.u = np.array([1.0, 2.0])
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, description="simulation time"))
        self.register_variable(Float64("u", causality=Fmi3Causality.input, description="the array input",
                                       dimensions=[Dimension(start="2")]))
        self.register_variable(Float64("total", causality=Fmi3Causality.output, description="u[1] + u[2]",
                                       getter=lambda: float(self.u.sum())))

    def do_step(self, current_time, step_size):
        self.time = current_time + step_size
        return True
