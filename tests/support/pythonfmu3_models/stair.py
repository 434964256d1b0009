"""Stair: a counter that starts at 1 and counts the seconds, after the Modelica Reference FMU Stair; at t = 9 s
(counter = 10) the step asks the master to end the simulation (fmi3DoStep's terminateSimulation, FMI 3.0.2
section 4.2.1). Written for cargo-cosim's cross-tool tests (tests/master/test_master_pythonfmu3.py).
"""

import math

from pythonfmu3 import Float64, Fmi3Causality, Fmi3Initial, Fmi3Slave, Fmi3StepResult, Fmi3Variability, Int32

END_S = 9.0
# the step ends at t_k + h, which rounding puts a few ulp beside the whole second it reaches (0.1 + ... + 0.1):
# far below any step size, far above the rounding
EVENT_TOLERANCE_S = 1e-9


class Stair(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = "counter = 1 + whole seconds elapsed; terminates the simulation at t = 9 s"
        self.time = 0.0
        self.counter = 1
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, description="simulation time"))
        self.register_variable(Int32("counter", causality=Fmi3Causality.output, variability=Fmi3Variability.discrete,
                                     initial=Fmi3Initial.exact, description="1 + the whole seconds elapsed"))

    def do_step(self, current_time, step_size):
        end_s = current_time + step_size
        self.counter = 1 + math.floor(end_s + EVENT_TOLERANCE_S)
        self.time = end_s
        return Fmi3StepResult(terminateSimulation=end_s >= END_S - EVENT_TOLERANCE_S)
