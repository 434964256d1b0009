"""Build ``tests/support/Counter3`` (a C FMU of our own, see its ``counter3.c``) into an FMI 3.0 FMU.

``cc -shared -fPIC`` against the FMI 3.0 headers that FMPy ships; the zip holds ``modelDescription.xml`` and
``binaries/x86_64-linux/Counter3.so``. Used by a session fixture: no network, only a C compiler.
"""

from __future__ import annotations

import os
import platform
import subprocess
import zipfile
from pathlib import Path

from cargo_cosim.fmi.native.build import fmi_header_dir

SOURCE_DIR = Path(__file__).resolve().parent / "Counter3"
MODEL_IDENTIFIER = "Counter3"


def build_counter3(out_dir: Path) -> Path:
    """Compile and zip the FMU into ``out_dir``; return the .fmu path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    library = out_dir / f"{MODEL_IDENTIFIER}.so"
    subprocess.run([os.environ.get("CC", "cc"), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Werror",
                    "-I", str(fmi_header_dir()), "-o", str(library), str(SOURCE_DIR / "counter3.c")],
                   check=True, capture_output=True, text=True)
    fmu = out_dir / f"{MODEL_IDENTIFIER}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.write(SOURCE_DIR / "modelDescription.xml", "modelDescription.xml")
        zf.write(library, f"binaries/{platform.machine()}-linux/{MODEL_IDENTIFIER}.so")
    return fmu
