"""Fixtures of the master tests: tiny pythonfmu FMUs built once per session into a temporary folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from support.mini_fmu_sources import SOURCES


@pytest.fixture(scope="session")
def mini_fmus(tmp_path_factory) -> dict:
    """name -> path of a built .fmu (MiniRoad, MiniMass, MiniGain)."""
    from pythonfmu import FmuBuilder

    folder = tmp_path_factory.mktemp("mini_fmus")
    out = {}
    for name, source in SOURCES.items():
        script = folder / f"{name.lower()}.py"
        script.write_text(source)
        out[name] = Path(FmuBuilder.build_FMU(script, dest=folder))
    return out


@pytest.fixture(autouse=True)
def _fmu_cache(tmp_path_factory, monkeypatch):
    """Unpack FMUs into a per-session cache folder, not into the user's ~/.cache."""
    monkeypatch.setenv("CARGO_COSIM_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture(scope="session")
def cargo_ssp(system_ssp) -> Path:
    """The repository's ``ssp/`` packed with freshly built FMUs (the project-wide ``system_ssp`` fixture)."""
    return system_ssp


@pytest.fixture(scope="session")
def string_counter_fmu(tmp_path_factory) -> Path:
    """``tests/support/StringCounter`` (a C FMU of our own that ends the run the FMI 2.0 way and has
    Real/Integer/Boolean/String/Enumeration variables), compiled with ``cc`` once per session."""
    from support.string_counter_fmu import build_string_counter

    return build_string_counter(tmp_path_factory.mktemp("string_counter"))


@pytest.fixture(scope="session")
def counter3_fmu(tmp_path_factory) -> Path:
    """``tests/support/Counter3`` (a C FMU of our own that ends the run the FMI 3.0 way and has Float64, Float32,
    Int32, Int8, UInt16, Boolean, String and Enumeration variables), compiled with ``cc`` once per session."""
    from support.counter3_fmu import build_counter3

    return build_counter3(tmp_path_factory.mktemp("counter3"))


@pytest.fixture(scope="session")
def wide3_fmu(tmp_path_factory) -> Path:
    """``tests/support/Wide3`` (a C FMU of our own with Int64, UInt32, UInt64 and Binary variables), compiled with
    ``cc`` once per session."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "support"))
    from support.counter3_fmu import build_wide3

    return build_wide3(tmp_path_factory.mktemp("wide3"))


@pytest.fixture(scope="session")
def arrays3_fmu(tmp_path_factory) -> Path:
    """``tests/support/Arrays3`` (a C FMU of our own with Float64, String, Binary and Enumeration arrays in and
    out), compiled with ``cc`` once per session."""
    from support.counter3_fmu import build_arrays3

    return build_arrays3(tmp_path_factory.mktemp("arrays3"))


@pytest.fixture(scope="session")
def gain3_fmu(tmp_path_factory) -> Path:
    """``tests/support/Gain3`` (a C FMU of our own: y = k u + bias on arrays of n elements, n a structural
    parameter), compiled with ``cc`` once per session."""
    from support.counter3_fmu import build_gain3

    return build_gain3(tmp_path_factory.mktemp("gain3"))


@pytest.fixture(scope="session")
def pythonfmu3_fmus(tmp_path_factory) -> dict:
    """model identifier -> .fmu of ``tests/support/pythonfmu3_models`` (Feedthrough, BouncingBall, Stair, Gain,
    ArrayInput), built once per session by the third-party exporter pythonfmu3 (its FMI 3.0 C++ binary)."""
    from support.pythonfmu3_fmus import build_pythonfmu3_fmus

    return build_pythonfmu3_fmus(tmp_path_factory.mktemp("pythonfmu3"))
