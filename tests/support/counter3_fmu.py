"""Build the FMI 3.0 test FMUs of our own in ``tests/support`` (C, see their sources): ``Counter3``
(``Counter3/counter3.c``), ``Wide3`` (``Wide3/wide3.c``), ``Arrays3`` (``Arrays3/arrays3.c``) and ``Gain3``
(``Gain3/gain3.c``).

``cc -shared -fPIC`` against the FMI 3.0 headers that FMPy ships; the zip holds ``modelDescription.xml`` and
``binaries/x86_64-linux/<Model>.so``. Used by session fixtures: no network, only a C compiler.
"""

from __future__ import annotations

import os
import platform
import subprocess
import zipfile
from pathlib import Path
from typing import Optional

from cargo_cosim.fmi.native.build import fmi_header_dir

SUPPORT_DIR = Path(__file__).resolve().parent
SOURCE_DIR = SUPPORT_DIR / "Counter3"
MODEL_IDENTIFIER = "Counter3"


def build_fmu3(model: str, out_dir: Path, model_description: Optional[str] = None) -> Path:
    """Compile ``tests/support/<model>/<model lower case>.c`` and zip the FMU into ``out_dir``; the .fmu path.
    ``model_description``: the text to ship instead of ``tests/support/<model>/modelDescription.xml``."""
    source_dir = SUPPORT_DIR / model
    out_dir.mkdir(parents=True, exist_ok=True)
    library = out_dir / f"{model}.so"
    subprocess.run([os.environ.get("CC", "cc"), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Werror",
                    "-I", str(fmi_header_dir()), "-o", str(library), str(source_dir / f"{model.lower()}.c")],
                   check=True, capture_output=True, text=True)
    fmu = out_dir / f"{model}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        if model_description is None:
            zf.write(source_dir / "modelDescription.xml", "modelDescription.xml")
        else:
            zf.writestr("modelDescription.xml", model_description)
        zf.write(library, f"binaries/{platform.machine()}-linux/{model}.so")
    return fmu


def build_counter3(out_dir: Path) -> Path:
    """Compile and zip Counter3 into ``out_dir``; return the .fmu path."""
    return build_fmu3(MODEL_IDENTIFIER, out_dir)


def build_wide3(out_dir: Path) -> Path:
    """Compile and zip Wide3 into ``out_dir``; return the .fmu path."""
    return build_fmu3("Wide3", out_dir)


def build_arrays3(out_dir: Path) -> Path:
    """Compile and zip Arrays3 into ``out_dir``; return the .fmu path."""
    return build_fmu3("Arrays3", out_dir)


def build_gain3(out_dir: Path) -> Path:
    """Compile and zip Gain3 (arrays sized by the structural parameter n) into ``out_dir``; return the .fmu path."""
    return build_fmu3("Gain3", out_dir)

