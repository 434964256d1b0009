"""Code shared by the tests, importable as ``support.<module>`` (``pythonpath = ["tests"]`` in pyproject.toml).

Test modules import helpers only from here, never from each other (``tests/test_test_hygiene.py``):

- ``fake_components``: in-memory components and flat systems for the master (libcosim's mock_slave idea);
- ``mini_fmu_sources``, ``mini_systems``: tiny pythonfmu models and the flat systems built from them;
- ``fmu_test_harness``: an FMU unpacked and driven through FMPy's raw FMI 2.0 calls;
- ``dependency_probe``: the ModelStructure dependencies measured by perturbation;
- ``ssp_toys``: small SSD/SSV/SSM texts and toy FMUs for the SSP reader;
- ``counter3_fmu``, ``string_counter_fmu``: C FMUs of our own (sources in ``Counter3/``, ``StringCounter/``);
- ``fmu_models/``: FMU model scripts built by the tests; ``scripts/``: programs the tests run in a subprocess.
"""

from pathlib import Path

#: Programs the tests run in a fresh interpreter: ``[sys.executable, str(SCRIPTS / "<name>.py"), *args]``.
SCRIPTS = Path(__file__).resolve().parent / "scripts"
