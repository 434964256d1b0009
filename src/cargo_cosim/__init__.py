"""cargo-cosim: FMI 2.0 co-simulation of cargo secured by six pretensioned ropes on a truck platform.

Reference: Zhang et al., "Stability Analysis of a Vehicle-Cargo Securing System for Autonomous Trucks Based on
6-SPS-Type Parallel Mechanisms", Machines 2023, 11, 745 (equation numbers in docstrings are the paper's).
"""

__version__ = "0.1.0"
