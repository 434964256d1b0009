"""FMU authoring on top of pythonfmu (its Fmi2Slave API and modelDescription writer).

- ``runtime/``: the base class :class:`~cargo_cosim.fmi.runtime.CargoSlave` and what it needs (described
  variables, units, complete modelDescription, state snapshots); bundled into every FMU.
- ``binary/``: the FMUs' FMI 2.0 binary (C): embeds Python and calls the model through the interface declared in
  ``runtime/binary_interface.py`` (fmi2Error for errors, host-independent libpython, the GUID check).
- ``build``: ``build_fmu(model_script, out_dir)`` and ``build_all(out_dir)``.

This package's ``__init__`` imports nothing, so that ``import cargo_cosim.fmi.build`` stays cheap and the
runtime can be imported without the build machinery.
"""
