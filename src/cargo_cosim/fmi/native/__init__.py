"""Native (C) FMUs: every model also as an FMI 2.0 and an FMI 3.0 co-simulation FMU with no Python inside.

- :mod:`.contract`: the variable contract, read from the pythonfmu FMU class's own modelDescription;
- :mod:`.description`: from the contract, the FMI 2.0 and FMI 3.0 modelDescription.xml, the FMI 3.0
  buildDescription.xml and the C variable table ``model_variables.h`` (nothing written twice by hand);
- :mod:`.build`: compile ``models/common`` + ``models/<Model>`` for linux64 and win64 (MinGW-w64) and write
  reproducible FMUs.
"""

from .build import NATIVE_MODELS, NativeBuild, build_native_fmu, build_native_fmus, native_file_name

__all__ = ["NATIVE_MODELS", "NativeBuild", "build_native_fmu", "build_native_fmus", "native_file_name"]
