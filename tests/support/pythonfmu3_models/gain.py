"""Gain: y[i] = k[i] u[i] on arrays of n elements, n a structural parameter (UInt64; FMI 3.0 section 2.4.6.5)
that sizes k, u and y through ``<Dimension valueReference=...>``. Setting n resizes the arrays to
k = 1, 2, ..., n and u = 0.5 everywhere (the start values of n = 3 extended). Written for cargo-cosim's
cross-tool tests (tests/master/test_master_pythonfmu3.py).
"""

import numpy as np
from pythonfmu3 import Dimension, Float64, Fmi3Causality, Fmi3Initial, Fmi3Slave, Fmi3Variability, UInt64

U_START = 0.5


class Gain(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = "y = k u elementwise, arrays sized by the structural parameter n"
        self.time = 0.0
        self._resize(3)
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, description="simulation time"))
        self.register_variable(UInt64("n", causality=Fmi3Causality.structuralParameter,
                                      variability=Fmi3Variability.fixed, initial=Fmi3Initial.exact,
                                      description="number of elements of k, u and y", setter=self._resize))
        size = [Dimension(valueReference=str(self.vars_by_name("n").value_reference))]
        self.register_variable(Float64("k", causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                       dimensions=size, description="the gains", setter=self._writer("k")))
        self.register_variable(Float64("u", causality=Fmi3Causality.input, dimensions=size,
                                       description="the input", setter=self._writer("u")))
        self.register_variable(Float64("y", causality=Fmi3Causality.output, dimensions=size,
                                       description="k u elementwise", getter=lambda: (self.k * self.u).tolist()))

    def vars_by_name(self, name):
        return next(v for v in self.vars.values() if v.name == name)

    def _resize(self, n):
        self.n = int(n)
        self.k = np.arange(1.0, self.n + 1.0)
        self.u = np.full(self.n, U_START)

    def _writer(self, attribute):
        # pythonfmu3 0.3.4's default array setter calls np.reshape(..., newshape=...), which NumPy 2.4 removed
        def write(values):
            setattr(self, attribute, np.asarray(values, dtype=float).reshape(getattr(self, attribute).shape))
        return write

    def do_step(self, current_time, step_size):
        self.time = current_time + step_size
        return True
