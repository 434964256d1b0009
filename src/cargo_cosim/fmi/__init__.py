"""FMU authoring on top of pythonfmu.

- ``runtime/``: the base class :class:`~cargo_cosim.fmi.runtime.CargoSlave` and what it needs (described
  variables, units, complete modelDescription, state snapshots); bundled into every FMU.
- ``shim/``: the C status shim that gives pythonfmu FMUs a real fmi2Error.
- ``build``: ``build_fmu(model_script, out_dir)`` and ``build_all(out_dir)``.

This package's ``__init__`` imports nothing, so that ``import cargo_cosim.fmi.build`` stays cheap and the
runtime can be imported without the build machinery.
"""
