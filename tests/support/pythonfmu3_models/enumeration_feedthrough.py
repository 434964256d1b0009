"""EnumerationFeedthrough: one Enumeration input copied to one Enumeration output, the type the Feedthrough model
leaves out: pythonfmu3 0.3.4's Fmi3SlaveBase.get_int64 and set_int64 read ``var.dimensions`` and call
``var.size()``, which its Enumeration class (not Arrayable) lacks, so the build (which reads the input's start
value) fails with AttributeError. Kept for the strict xfail that documents it (tests/master/test_master_pythonfmu3.py).
"""

from enum import Enum

from pythonfmu3 import Enumeration, Fmi3Causality, Fmi3Slave
from pythonfmu3.variable_types import EnumerationType


class Level(Enum):
    low = 1
    mid = 2
    high = 3


class EnumerationFeedthrough(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = "an Enumeration input copied to an Enumeration output"
        self.level_in = Level.mid.value
        level = EnumerationType("Level", values=Level)
        self.register_variable(Enumeration("level_in", causality=Fmi3Causality.input, description="level input"),
                               var_type=level)
        self.register_variable(Enumeration("level_out", causality=Fmi3Causality.output, description="level output",
                                           getter=lambda: self.level_in), var_type=level)

    def do_step(self, current_time, step_size):
        return True
