"""The native VehicleSuspension FMU under its historical name: ``build_c_fmu(out_dir)`` ->
``out_dir/VehicleSuspensionC.fmu`` (FMI 2.0, linux64 + win64), built by :mod:`cargo_cosim.fmi.native` like every
native FMU (``models/common`` + ``models/VehicleSuspension``; variables generated from the pythonfmu FMU).
Kept for the ``c-vehicle`` variant, the swap verification and their tests."""

from __future__ import annotations

from pathlib import Path

from ..errors import FmuBuildError
from ..fmi.native.build import C_ROOT, build_native_fmu, find_compiler, fmi_header_dir, model_identifier

MODEL = "VehicleSuspension"
MODEL_IDENTIFIER = model_identifier(MODEL, "2.0")
"""``VehicleSuspensionC``: the library's and the FMU file's base name (the model is ``VehicleSuspension``)."""
SOURCE_DIR = C_ROOT / MODEL
"""The model's C core (``models/VehicleSuspension``); the FMI glue is in ``models/common``."""


def find_c_compiler() -> str:
    """Path of the C compiler (``$CC``, ``cc`` or ``gcc``); FmuBuildError if there is none."""
    found = find_compiler("linux")
    if found is None:
        raise FmuBuildError(f"cannot build the C FMU {MODEL_IDENTIFIER}: no C compiler found (looked for $CC, cc, "
                            "gcc on PATH); install one (e.g. 'apt-get install gcc') or set CC")
    return found


def fmi2_header_dir() -> Path:
    """FMPy's folder with the FMI 2.0 (and 3.0) headers."""
    return fmi_header_dir()


def build_c_fmu(out_dir: Path, c_root: Path = C_ROOT) -> Path:
    """Build ``out_dir/VehicleSuspensionC.fmu`` (the native FMI 2.0 FMU; win64 too where MinGW is present).

    Raises:
        FmuBuildError: no C compiler, missing sources, or the compiler failed.
    """
    find_c_compiler()
    path, _ = build_native_fmu(MODEL, "2.0", Path(out_dir), c_root=c_root)
    return path


__all__ = ["MODEL_IDENTIFIER", "SOURCE_DIR", "build_c_fmu", "find_c_compiler", "fmi2_header_dir"]
