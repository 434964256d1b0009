"""Build the FMI 3.0 test FMUs of ``tests/support/pythonfmu3_models`` with the third-party exporter pythonfmu3
(``python -m pythonfmu3 build``, pinned in pyproject.toml's ``[test]`` extra): our model sources, its prebuilt
C++ co-simulation binary (cppfmu, ``pythonfmu3/resources/binaries``), which nobody here wrote.

Each model file holds one ``Fmi3Slave`` subclass; the FMU is named after the class (its modelIdentifier).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Dict

MODELS_DIR = Path(__file__).resolve().parent / "pythonfmu3_models"
# model identifier -> source file (the FMU's resources/ get a copy of the file and of pythonfmu3's Python side)
MODELS = {"Feedthrough": "feedthrough.py", "BouncingBall": "bouncing_ball.py", "Stair": "stair.py",
          "Gain": "gain.py", "ArrayInput": "array_input.py"}
# kept apart: its build fails on pythonfmu3 0.3.4 (the strict xfail that documents it builds it itself)
ENUMERATION_MODEL = "enumeration_feedthrough.py"


def build_pythonfmu3_model(source: str, out_dir: Path) -> subprocess.CompletedProcess:
    """``python -m pythonfmu3 build -f <source> -d <out_dir>`` in this interpreter; the finished process."""
    out_dir.mkdir(parents=True, exist_ok=True)
    return subprocess.run([sys.executable, "-m", "pythonfmu3", "build", "-f", str(MODELS_DIR / source), "-d",
                           str(out_dir)], capture_output=True, text=True, check=False)


def build_pythonfmu3_fmus(out_dir: Path) -> Dict[str, Path]:
    """Build every model of :data:`MODELS` into ``out_dir``; model identifier -> .fmu path. A failed build raises
    naming the model and quoting the exporter's last line."""
    fmus = {}
    for name, source in MODELS.items():
        done = build_pythonfmu3_model(source, out_dir)
        fmu = out_dir / f"{name}.fmu"
        if done.returncode != 0 or not fmu.is_file():
            last = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
            raise RuntimeError(f"pythonfmu3 build of {source} failed (exit {done.returncode}): {last}")
        fmus[name] = fmu
    return fmus
