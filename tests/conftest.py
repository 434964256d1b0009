"""Project-wide fixtures. ``built_fmus``: every Python FMU of ``cargo_cosim.fmi.build.MODELS``, built once per test
run; ``built_native_fmus``: the native C FMUs beside them.

Under pytest-xdist every worker is its own session; the FMUs are built into one folder shared by all workers
(the parent of the workers' base temp folders), named by a digest of all their sources, under a file lock:
the first worker builds, the others wait and reuse. Without xdist the folder is in the session's temp folder.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
from pathlib import Path
from typing import Dict, Iterator

import pytest


@contextlib.contextmanager
def _file_lock(path: Path) -> Iterator[None]:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: every worker then builds its own copy
        yield
        return
    with open(path, "a+b") as handle:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


#: Fixtures that build the native FMUs (C compiler, linux64 and win64, ~25 s from a fresh cache on one core): a test
#: that uses one is ``slow`` by that alone, so the fast tier (``pytest -m "not slow"``) never pays for the build.
NATIVE_BUILD_FIXTURES = frozenset({"built_native_fmus", "built_c_vehicle", "system_ssp", "cargo_ssp"})


def pytest_collection_modifyitems(config, items) -> None:
    for item in items:
        if NATIVE_BUILD_FIXTURES.intersection(item.fixturenames) and item.get_closest_marker("slow") is None:
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory) -> Dict[str, Path]:
    """``{model name: Path}`` of freshly built FMUs, one per entry of ``cargo_cosim.fmi.build.MODELS``.

    Treat the files as read-only (they are shared between xdist workers); copy one before modifying it.
    """
    from cargo_cosim.fmi.build import MODELS, build_all, build_digest

    base = tmp_path_factory.getbasetemp()
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder = shared / f"cargo_cosim_fmus_{build_digest()[:16]}"
    with _file_lock(shared / f"{folder.name}.lock"):
        marker = folder / "BUILT"
        if not marker.is_file():
            build_all(folder)
            marker.write_text("complete\n")
    paths = {name: folder / f"{name}.fmu" for name in MODELS}
    missing = [str(p) for p in paths.values() if not p.is_file()]
    assert not missing, f"built_fmus: missing {missing}"
    return paths


@pytest.fixture(scope="session")
def built_native_fmus(built_fmus) -> Dict[str, Path]:
    """``{"VehicleSuspensionC": Path, "VehicleSuspensionC3": Path, ...}``: every native FMU (FMI 2.0 and 3.0),
    built once per test run beside the Python FMUs, under the same kind of lock, keyed by a digest of all
    their sources. Skips where there is no C compiler (the reason printed)."""
    from cargo_cosim.fmi.native.build import (
        FMI_VERSIONS,
        NATIVE_MODELS,
        build_native_fmus,
        find_compiler,
        native_file_name,
        native_sources_digest,
    )

    if find_compiler("linux") is None:
        pytest.skip("no C compiler (cc/gcc or $CC): the native FMUs cannot be built")
    folder = next(iter(built_fmus.values())).parent
    with _file_lock(folder.parent / f"{folder.name}.native.lock"):
        marker = folder / f"BUILT_NATIVE_{native_sources_digest()[:16]}"
        if not marker.is_file():
            for note in build_native_fmus(folder).notes:
                print(note)
            marker.write_text("complete\n")
    paths = {Path(native_file_name(m, v)).stem: folder / native_file_name(m, v)
             for m in NATIVE_MODELS for v in FMI_VERSIONS}
    missing = [str(p) for p in paths.values() if not p.is_file()]
    assert not missing, f"built_native_fmus: missing {missing}"
    return paths


@pytest.fixture(scope="session")
def built_c_vehicle(built_native_fmus) -> Path:
    """``VehicleSuspensionC.fmu``: the native FMI 2.0 VehicleSuspension (the ``c-vehicle`` variant's)."""
    return built_native_fmus["VehicleSuspensionC"]


@pytest.fixture(scope="session")
def system_ssp(built_fmus, built_native_fmus, tmp_path_factory) -> Path:
    """The repository's ``ssp/`` packed with every FMU its variants use, as ``cargo-cosim build`` packs it."""
    from cargo_cosim.ssp import pack_system

    repo = Path(__file__).resolve().parents[1]
    fmus = {path.name: path for path in list(built_fmus.values()) + list(built_native_fmus.values())}
    out = tmp_path_factory.mktemp("system_ssp") / "system.ssp"
    return pack_system(repo / "ssp", fmus, out)


@pytest.fixture(scope="session")
def ecos_executable() -> Path:
    """An executable copy of ecospy's native ``ecos`` (the wheel ships it without the exec bit), via the
    verification layer's :func:`~cargo_cosim.verification.hosts.ecos_host.ecos_executable`; skips, with the reason
    printed, where ecospy is missing or the binary cannot run here (Debian's libtbb12 missing)."""
    from cargo_cosim.verification.hosts import HostUnavailable
    from cargo_cosim.verification.hosts.ecos_host import runnable_ecos_executable

    if importlib.util.find_spec("ecospy") is None:
        pytest.skip("ecospy is not installed (pip install ecospy)")
    try:
        binary = runnable_ecos_executable()
    except HostUnavailable as exc:
        print(f"ecos cannot run here: {exc}")
        pytest.skip(str(exc))
    return binary
