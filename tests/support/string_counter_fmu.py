"""Build ``tests/support/StringCounter`` (a C FMU of our own, see its ``string_counter.c``) into an FMI 2.0 FMU.

``cc -shared -fPIC`` against the FMI 2.0 headers that FMPy ships; the zip holds ``modelDescription.xml`` and
``binaries/linux64/StringCounter.so``. Used by a session fixture: no network, only a C compiler.
"""

from __future__ import annotations

import os
import subprocess
import zipfile
from pathlib import Path

from cargo_cosim.cargo.c_vehicle import fmi2_header_dir

SOURCE_DIR = Path(__file__).resolve().parent / "StringCounter"
MODEL_IDENTIFIER = "StringCounter"


def build_string_counter(out_dir: Path) -> Path:
    """Compile and zip the FMU into ``out_dir``; return the .fmu path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    library = out_dir / f"{MODEL_IDENTIFIER}.so"
    subprocess.run([os.environ.get("CC", "cc"), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra", "-Werror",
                    "-I", str(fmi2_header_dir()), "-o", str(library), str(SOURCE_DIR / "string_counter.c")],
                   check=True, capture_output=True, text=True)
    fmu = out_dir / f"{MODEL_IDENTIFIER}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.write(SOURCE_DIR / "modelDescription.xml", "modelDescription.xml")
        zf.write(library, f"binaries/linux64/{MODEL_IDENTIFIER}.so")
    return fmu
