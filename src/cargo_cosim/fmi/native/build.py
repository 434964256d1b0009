"""Build the native FMUs: ``models/common`` (one FMI 2.0 and one FMI 3.0 wrapper for all models) plus the C files
of ``models/<Model>`` (the model's FMI-independent C core), for Linux x86_64 and, with Debian's MinGW-w64 cross
compiler (``gcc-mingw-w64-x86-64``), Windows x86_64.

For each model and FMI version, :func:`build_native_fmu`:

1. reads the contract from the pythonfmu FMU class ``models/<Model>/<Model>.py`` (:mod:`.contract`) and generates the
   modelDescription and ``model_variables.h`` from it (:mod:`.description`);
2. stages ``sources/``: the wrapper of that FMI version, ``cosim.c``/``cosim.h``, the model's ``*.c``/``*.h``,
   the generated headers and the FMI headers FMPy ships (so ``sources/`` compiles on its own), declared in
   ``<SourceFiles>`` (FMI 2.0) or ``sources/buildDescription.xml`` (FMI 3.0);
3. derives the GUID / instantiationToken from that content (:func:`.description.content_token`);
4. compiles ``binaries/linux64`` + ``binaries/win64`` (FMI 2.0) or ``binaries/x86_64-linux`` +
   ``binaries/x86_64-windows`` (FMI 3.0) in the staged folder with relative file names (no build path in a
   binary; MinGW's PE timestamp switched off), so the same sources and compilers give byte-identical binaries;
5. writes a deterministic zip (sorted entries, fixed dates and permissions) and renames it into place.

A missing compiler omits that platform and says so in one line (:attr:`NativeBuild.notes`); the rest is built.

File names: ``<Model>C.fmu`` (FMI 2.0, modelIdentifier ``<Model>C``) and ``<Model>C3.fmu`` (FMI 3.0,
modelIdentifier ``<Model>C3``): distinct from the pythonfmu ``<Model>.fmu`` and from each other, so one build
folder holds all three and no host that keys binaries by identifier mixes them up.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from ...errors import FmuBuildError
from . import description as desc
from .contract import Contract, load_contract

REPO_DIR = Path(__file__).resolve().parents[4]
MODELS_DIR = REPO_DIR / "models"  # models/<Model>/ (the script and the C core), models/common/ (the FMI wrappers)
C_ROOT = MODELS_DIR
COMMON = "common"
FMI_VERSIONS = ("2.0", "3.0")
NATIVE_MODELS: Tuple[str, ...] = ("RoadProfile", "VehicleSuspension", "CargoSecuring", "CargoSecuring6DOF",
                                  "DrivingManoeuvre")
"""Models with a native C implementation (``models/<Model>/model.c``), in build order."""

_FMI_HEADERS = {"2.0": ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
                "3.0": ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
_WRAPPER = {"2.0": "fmi2.c", "3.0": "fmi3.c"}
_OTHER_WRAPPER = {"2.0": "fmi3.c", "3.0": "fmi2.c"}
_GENERATED = ("model_variables.h", "fmu_token.h")
_PLATFORMS = {"2.0": {"linux": "linux64", "windows": "win64"},
              "3.0": {"linux": "x86_64-linux", "windows": "x86_64-windows"}}
_SUFFIX = {"linux": ".so", "windows": ".dll"}
COMMON_CFLAGS = ("-shared", "-O2", "-std=c99", "-Wall", "-Wextra")
LINUX_FLAGS = ("-fPIC", "-fvisibility=hidden")
"""Linux: ``-fvisibility=hidden`` exports only the FMI functions (the headers mark them visible)."""
WINDOWS_FLAGS = ("-static-libgcc", "-Wl,--no-insert-timestamp")
"""Windows: no libgcc DLL to ship; no link timestamp in the PE header (reproducible DLLs)."""
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_COMPILE_TIMEOUT_S = 300.0


@dataclass
class NativeBuild:
    """What :func:`build_native_fmus` built: ``{file stem: path}`` and one line per platform left out."""

    fmus: Dict[str, Path] = field(default_factory=dict)
    notes: List[str] = field(default_factory=list)


def native_file_name(model: str, fmi_version: str) -> str:
    """``VehicleSuspensionC.fmu`` (FMI 2.0) or ``VehicleSuspensionC3.fmu`` (FMI 3.0): stem = modelIdentifier."""
    return f"{model_identifier(model, fmi_version)}.fmu"


def model_identifier(model: str, fmi_version: str) -> str:
    return f"{model}C" if fmi_version == "2.0" else f"{model}C3"


def fmi_header_dir() -> Path:
    """FMPy's ``c-code`` folder with the FMI 2.0 and 3.0 headers."""
    try:
        import fmpy  # noqa: PLC0415 - FMPy only for the check after a build
    except ImportError as exc:  # pragma: no cover - fmpy is a dependency
        raise FmuBuildError(f"cannot build native FMUs: fmpy (it ships the FMI headers) is missing: {exc}") from exc
    folder = Path(fmpy.__file__).resolve().parent / "c-code"
    missing = [h for hs in _FMI_HEADERS.values() for h in hs if not (folder / h).is_file()]
    if missing:
        raise FmuBuildError(f"cannot build native FMUs: {', '.join(missing)} not found in {folder}")
    return folder


def find_compiler(platform: str) -> Optional[str]:
    """The C compiler for ``platform``: ``linux``: ``$CC``, ``cc`` or ``gcc``; ``windows``: ``$MINGW_CC`` or
    ``x86_64-w64-mingw32-gcc`` (Debian ``gcc-mingw-w64-x86-64``). None if there is none on PATH."""
    if platform == "linux":
        candidates = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc"]
    else:
        candidates = [os.environ["MINGW_CC"]] if os.environ.get("MINGW_CC") else ["x86_64-w64-mingw32-gcc"]
    for name in candidates:
        found = shutil.which(name)
        if found:
            return found
    return None


def missing_compiler_note(platform: str) -> str:
    if platform == "linux":
        return ("native FMUs: no C compiler (cc/gcc, or $CC) on PATH: linux binaries not built "
                "(apt-get install gcc)")
    return ("native FMUs: no MinGW-w64 cross compiler (x86_64-w64-mingw32-gcc, or $MINGW_CC) on PATH: win64 "
            "binaries not built (apt-get install gcc-mingw-w64-x86-64)")


def _model_files(model: str, c_root: Path) -> List[Path]:
    folder = c_root / model
    if not (folder / "model.c").is_file() or not (folder / "model.h").is_file():
        raise FmuBuildError(f"native FMU {model}: {folder} has no model.c/model.h (build from a source checkout)")
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix in (".c", ".h"))
    clash = [p.name for p in files if p.name in _GENERATED or p.name.startswith(("fmi2", "fmi3", "cosim.", "expm."))]
    if clash:
        raise FmuBuildError(f"native FMU {model}: {', '.join(clash)} in {folder} clash with the shared or "
                            f"generated sources")
    return files


def _common_files(fmi_version: str, c_root: Path) -> List[Path]:
    folder = c_root / COMMON
    names = ("cosim.c", "cosim.h", "expm.c", "expm.h", _WRAPPER[fmi_version])
    missing = [n for n in names if not (folder / n).is_file()]
    if missing:
        raise FmuBuildError(f"native FMUs: {', '.join(missing)} missing in {folder}")
    return [folder / n for n in names]


def _stage_sources(model: str, fmi_version: str, contract: Contract, c_root: Path) -> Dict[str, bytes]:
    """``{file name: bytes}`` of ``sources/`` except ``fmu_token.h`` (it depends on the token)."""
    headers = fmi_header_dir()
    files: Dict[str, bytes] = {}
    for path in [*_common_files(fmi_version, c_root), *_model_files(model, c_root),
                 *(headers / h for h in _FMI_HEADERS[fmi_version])]:
        files[path.name] = path.read_bytes()
    files["model_variables.h"] = desc.variables_header(contract).encode()
    return files


def _translation_units(files: Iterable[str]) -> List[str]:
    return sorted(n for n in files if n.endswith(".c"))


def _compile(compiler: str, platform: str, folder: Path, units: Sequence[str], output: str) -> bytes:
    flags = LINUX_FLAGS if platform == "linux" else WINDOWS_FLAGS
    command = [compiler, *COMMON_CFLAGS, *flags, "-I.", *units, "-o", output]
    if platform == "linux":
        command.append("-lm")
    try:
        done = subprocess.run(command, cwd=folder, capture_output=True, text=True, timeout=_COMPILE_TIMEOUT_S,
                              check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise FmuBuildError(f"compiling a native FMU failed: {' '.join(command)}: {exc}") from exc
    if done.returncode != 0 or not (folder / output).is_file():
        raise FmuBuildError(f"compiling a native FMU failed (exit code {done.returncode}) in {folder}: "
                            f"{' '.join(command)}\n{done.stderr.strip()}")
    data = (folder / output).read_bytes()
    (folder / output).unlink()
    return data


def _write_zip(target: Path, entries: Sequence[Tuple[str, bytes]]) -> None:
    handle, partial = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=".partial", dir=target.parent)
    os.close(handle)
    try:
        with zipfile.ZipFile(partial, "w") as archive:
            for name, data in sorted(entries):
                info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.create_system = 3  # unix, so that the permission bits below are honoured
                info.external_attr = (0o755 if name.startswith("binaries/") else 0o644) << 16
                archive.writestr(info, data, compresslevel=9)
        os.chmod(partial, 0o644)
        os.replace(partial, target)  # readers never see a partial FMU; parallel builds do not collide
    except BaseException:
        Path(partial).unlink(missing_ok=True)
        raise


def build_native_fmu(model: str, fmi_version: str, out_dir: Path, *, c_root: Path = C_ROOT,
                     models_dir: Path = MODELS_DIR, compilers: Optional[Dict[str, Optional[str]]] = None,
                     contract: Optional[Contract] = None) -> Tuple[Path, List[str]]:
    """Build ``out_dir/<Model>C.fmu`` (FMI 2.0) or ``<Model>C3.fmu`` (FMI 3.0).

    Args:
        compilers: ``{"linux": path or None, "windows": path or None}`` (default :func:`find_compiler`).
        contract: the model's contract (default: read from ``models_dir/<Model>/<Model>.py``).

    Returns:
        (path of the FMU, notes: one line per platform left out for want of a compiler).

    Raises:
        FmuBuildError: missing sources or headers, no compiler for any platform, or a compiler failed.
    """
    if fmi_version not in FMI_VERSIONS:
        raise FmuBuildError(f"FMI version {fmi_version!r} is not supported (one of {', '.join(FMI_VERSIONS)})")
    compilers = compilers if compilers is not None else {p: find_compiler(p) for p in ("linux", "windows")}
    contract = contract if contract is not None else load_contract(Path(models_dir) / model / f"{model}.py")
    identifier = model_identifier(model, fmi_version)
    sources = _stage_sources(model, fmi_version, contract, Path(c_root))
    names = sorted([*sources, "fmu_token.h"])
    units = _translation_units(names)
    if fmi_version == "2.0":
        describe = lambda token: desc.fmi2_model_description(contract, identifier, units, token)  # noqa: E731
    else:
        sources["buildDescription.xml"] = desc.fmi3_build_description(identifier, units)
        describe = lambda token: desc.fmi3_model_description(contract, identifier, token)  # noqa: E731
    token = desc.content_token(fmi_version, describe(desc.TOKEN_PLACEHOLDER), sources.items())
    sources["fmu_token.h"] = desc.token_header(token).encode()
    notes = [missing_compiler_note(p) for p in ("linux", "windows") if not compilers.get(p)]
    if not any(compilers.get(p) for p in ("linux", "windows")):
        raise FmuBuildError(f"cannot build {identifier}.fmu: " + "; ".join(notes))
    entries = [("modelDescription.xml", describe(token))]
    entries += [(f"sources/{name}", data) for name, data in sources.items()]
    with tempfile.TemporaryDirectory(prefix=f"native_{identifier}_") as tmp:
        folder = Path(tmp) / "sources"
        folder.mkdir()
        for name, data in sources.items():
            (folder / name).write_bytes(data)
        for platform in ("linux", "windows"):
            compiler = compilers.get(platform)
            if not compiler:
                continue
            output = identifier + _SUFFIX[platform]
            binary = _compile(compiler, platform, folder, units, output)
            entries.append((f"binaries/{_PLATFORMS[fmi_version][platform]}/{output}", binary))
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{identifier}.fmu"
    _write_zip(target, entries)
    return target, notes


def build_native_fmus(out_dir: Path, models: Sequence[str] = NATIVE_MODELS,
                      versions: Sequence[str] = FMI_VERSIONS, **kwargs) -> NativeBuild:
    """Build every native FMU of ``models`` for ``versions``; notes on left-out platforms are reported once."""
    result = NativeBuild()
    compilers = kwargs.pop("compilers", None) or {p: find_compiler(p) for p in ("linux", "windows")}
    for model in models:
        contract = load_contract(Path(kwargs.get("models_dir", MODELS_DIR)) / model / f"{model}.py")
        for version in versions:
            path, notes = build_native_fmu(model, version, out_dir, compilers=compilers, contract=contract, **kwargs)
            result.fmus[path.stem] = path
            result.notes += [n for n in notes if n not in result.notes]
    return result


def native_sources_digest(c_root: Path = C_ROOT, models_dir: Path = MODELS_DIR) -> str:
    """SHA-256 over everything a native build reads (for caches of built FMUs, e.g. the test fixture)."""
    from ..build import build_digest  # noqa: PLC0415 - FMPy only for the check after a build

    h = hashlib.sha256(build_digest(models_dir).encode())
    for path in sorted(Path(c_root).rglob("*.[ch]")):
        h.update(f"{path.relative_to(c_root).as_posix()}\0".encode() + path.read_bytes())
    for path in sorted(Path(__file__).parent.glob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()


__all__ = ["C_ROOT", "FMI_VERSIONS", "NATIVE_MODELS", "NativeBuild", "build_native_fmu", "build_native_fmus",
           "find_compiler", "fmi_header_dir", "missing_compiler_note", "model_identifier", "native_file_name",
           "native_sources_digest"]
