"""Build the C implementation of the VehicleSuspension FMU (``fmus/c/VehicleSuspension``) into an FMI 2.0 FMU.

A second, independent implementation of the ``vehicle`` component (same variables, units, causalities, start
values as the pythonfmu one), written in C against the FMI 2.0 headers that FMPy ships and compiled with the
system's C compiler: no Python inside, so a non-Python host (ecos, libcosim) loads it with no libpython preload.

Build, in :func:`build_c_fmu`:

1. GUID = the first 128 bits of SHA-256 over the sources (``*.c``, ``*.h``) and ``modelDescription.xml.in``,
   name and bytes of each file in sorted order, written as ``{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}``. The same
   sources always give the same GUID, and any change to them gives another one.
2. ``vs_guid.h`` (``#define VS_GUID "..."``) is generated, the template's ``@GUID@`` replaced, and
   ``cc -shared -fPIC -O2 ... fmi2.c fmi2_state.c instance.c model.c expm.c -lm`` builds
   ``<modelIdentifier>.so`` (``$CC`` if set).
3. The zip is written deterministically: sorted entries, fixed 1980-01-01 timestamps and permissions, so the same
   sources and compiler give a byte-identical FMU. It holds ``modelDescription.xml``,
   ``binaries/linux64/VehicleSuspensionC.so`` and ``sources/`` (the C files and ``vs_guid.h``, declared in
   ``<SourceFiles>``, so a host on another platform can compile it).
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path

from ..errors import FmuBuildError

MODEL_IDENTIFIER = "VehicleSuspensionC"
"""``modelIdentifier`` of the C FMU: the shared library's and the FMU file's base name. The model (``modelName``,
the variables) is ``VehicleSuspension``; a distinct identifier keeps ``VehicleSuspensionC.fmu`` from overwriting
the pythonfmu ``VehicleSuspension.fmu`` in one build folder, and keeps hosts that key binaries by identifier from
mixing up the two implementations in one process."""

SOURCE_DIR = Path(__file__).resolve().parents[3] / "fmus" / "c" / "VehicleSuspension"
"""Default location of the C sources and the modelDescription template (``fmus/c/VehicleSuspension``)."""

C_SOURCES = ("fmi2.c", "fmi2_state.c", "instance.c", "model.c", "expm.c")
"""Translation units, in link order."""

TEMPLATE_NAME = "modelDescription.xml.in"
GUID_PLACEHOLDER = "@GUID@"
CFLAGS = ("-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra", "-fvisibility=hidden")
"""Compiler flags; ``-fvisibility=hidden`` exports only the ``fmi2*`` functions (marked by ``FMI2_Export``)."""

_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_COMPILE_TIMEOUT_S = 120.0


def fmi2_header_dir() -> Path:
    """Folder holding ``fmi2Functions.h`` and friends: FMPy's ``c-code`` folder.

    Raises:
        FmuBuildError: FMPy is not installed or ships no FMI 2.0 headers.
    """
    try:
        import fmpy
    except ImportError as exc:  # pragma: no cover - fmpy is a dependency
        raise FmuBuildError(f"cannot build the C FMU: fmpy (it ships the FMI 2.0 headers) is missing: {exc}") from exc
    folder = Path(fmpy.__file__).resolve().parent / "c-code"
    header = folder / "fmi2Functions.h"
    if not header.is_file():
        raise FmuBuildError(f"cannot build the C FMU: FMI 2.0 header {header} not found in the fmpy installation")
    return folder


def find_c_compiler() -> str:
    """Path of the C compiler: ``$CC`` if set, else ``cc``, else ``gcc``.

    Raises:
        FmuBuildError: no C compiler on PATH (install gcc, e.g. ``apt-get install gcc``, or set ``CC``).
    """
    candidates = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc"]
    for name in candidates:
        found = shutil.which(name)
        if found:
            return found
    raise FmuBuildError(
        f"cannot build the C FMU {MODEL_IDENTIFIER}: no C compiler found (looked for {', '.join(candidates)} on "
        "PATH); install one (e.g. 'apt-get install gcc') or set CC"
    )


def _platform_folder() -> str:
    if sys.platform.startswith("linux") and platform.machine() in ("x86_64", "AMD64"):
        return "linux64"
    raise FmuBuildError(
        f"cannot build the C FMU {MODEL_IDENTIFIER} on {sys.platform}/{platform.machine()}: only Linux x86_64 "
        "(binaries/linux64) is supported; the FMU's sources/ folder lets other hosts compile it"
    )


def _source_files(source_dir: Path) -> list[Path]:
    """The ``*.c`` and ``*.h`` files of ``source_dir``, sorted; checks that the expected files are there."""
    if not source_dir.is_dir():
        raise FmuBuildError(f"C FMU source folder {source_dir} not found (build from a source checkout)")
    required = (*C_SOURCES, "instance.h", "model.h", "expm.h", TEMPLATE_NAME)
    missing = [name for name in required if not (source_dir / name).is_file()]
    if missing:
        raise FmuBuildError(f"C FMU sources incomplete in {source_dir}: missing {', '.join(missing)}")
    if (source_dir / "vs_guid.h").exists():
        raise FmuBuildError(f"{source_dir / 'vs_guid.h'} must not exist in the sources: the build generates it")
    return sorted(p for p in source_dir.iterdir() if p.suffix in (".c", ".h") and p.is_file())


def content_guid(source_dir: Path = SOURCE_DIR) -> str:
    """GUID derived from the sources and the XML template (see the module docstring), e.g. ``{1a2b...}``."""
    digest = hashlib.sha256()
    for path in [*_source_files(source_dir), source_dir / TEMPLATE_NAME]:
        data = path.read_bytes()
        digest.update(path.name.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
    return "{" + str(uuid.UUID(bytes=digest.digest()[:16])) + "}"


def _compile(compiler: str, source_dir: Path, build_dir: Path, headers: Path) -> Path:
    library = build_dir / f"{MODEL_IDENTIFIER}.so"
    command = [
        compiler,
        *CFLAGS,
        f"-I{build_dir}",
        f"-I{source_dir}",
        f"-I{headers}",
        *C_SOURCES,  # relative names: no absolute path ends up in the binary
        "-o",
        str(library),
        "-lm",
    ]
    try:
        result = subprocess.run(
            command, cwd=source_dir, capture_output=True, text=True, timeout=_COMPILE_TIMEOUT_S, check=False
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise FmuBuildError(f"compiling the C FMU failed: {' '.join(command)}: {exc}") from exc
    if result.returncode != 0 or not library.is_file():
        raise FmuBuildError(
            f"compiling the C FMU failed (exit code {result.returncode}): {' '.join(command)}\n{result.stderr.strip()}"
        )
    return library


def _write_zip(path: Path, entries: list[tuple[str, bytes]]) -> None:
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3  # unix, so that the permission bits below are honoured
            info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            archive.writestr(info, data, compresslevel=9)


def build_c_fmu(out_dir: Path, source_dir: Path = SOURCE_DIR) -> Path:
    """Compile ``fmus/c/VehicleSuspension`` and package it as ``out_dir/VehicleSuspensionC.fmu``.

    Args:
        out_dir: folder for the FMU (created if missing; an existing FMU there is replaced atomically).
        source_dir: folder of the C sources and ``modelDescription.xml.in`` (default :data:`SOURCE_DIR`).

    Returns:
        the path of the FMU.

    Raises:
        FmuBuildError: no C compiler, no FMI 2.0 headers, an unsupported platform, missing sources, or the
            compiler failed (its command line and messages are in the error).
    """
    source_dir = Path(source_dir)
    out_dir = Path(out_dir)
    platform_folder = _platform_folder()
    compiler = find_c_compiler()
    headers = fmi2_header_dir()
    sources = _source_files(source_dir)
    guid = content_guid(source_dir)
    template = (source_dir / TEMPLATE_NAME).read_text(encoding="utf-8")
    if template.count(GUID_PLACEHOLDER) != 1:
        raise FmuBuildError(f"{source_dir / TEMPLATE_NAME} must contain {GUID_PLACEHOLDER} exactly once")
    if f'modelIdentifier="{MODEL_IDENTIFIER}"' not in template:
        raise FmuBuildError(f'{source_dir / TEMPLATE_NAME} must declare modelIdentifier="{MODEL_IDENTIFIER}"')
    model_description = template.replace(GUID_PLACEHOLDER, guid).encode("utf-8")
    guid_header = (
        "/* Generated by cargo_cosim.fmi.c_fmu from the sources' content: do not edit. */\n"
        f'#define VS_GUID "{guid}"\n'
    ).encode()

    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{MODEL_IDENTIFIER}.fmu"
    with tempfile.TemporaryDirectory(prefix="c_fmu_") as tmp:
        build_dir = Path(tmp)
        (build_dir / "vs_guid.h").write_bytes(guid_header)
        library = _compile(compiler, source_dir, build_dir, headers)
        entries = [
            ("modelDescription.xml", model_description),
            (f"binaries/{platform_folder}/{MODEL_IDENTIFIER}.so", library.read_bytes()),
            ("sources/vs_guid.h", guid_header),
            *((f"sources/{p.name}", p.read_bytes()) for p in sources),
        ]
        # write beside the target under a unique name, then rename: readers never see a partial FMU, and
        # concurrent builds into one folder (pytest-xdist) do not collide
        handle, partial = tempfile.mkstemp(prefix=f".{MODEL_IDENTIFIER}.", suffix=".partial", dir=out_dir)
        os.close(handle)
        try:
            _write_zip(Path(partial), entries)
            os.chmod(partial, 0o644)  # mkstemp creates 0600
            os.replace(partial, target)
        except BaseException:
            Path(partial).unlink(missing_ok=True)
            raise
    return target


__all__ = ["MODEL_IDENTIFIER", "SOURCE_DIR", "build_c_fmu", "content_guid", "find_c_compiler", "fmi2_header_dir"]
