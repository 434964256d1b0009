"""Build the cargo-cosim FMUs: ``build_fmu(model_script, out_dir) -> Path`` and ``build_all(out_dir) -> dict``.

An FMU is a zip (FMI 2.0 section 2.3)::

    modelDescription.xml            written by the model class itself (runtime/description.py)
    binaries/linux64/<id>.so        our FMI 2.0 binary (binary/: embeds Python, builds and calls the model
                                    through the interface of runtime/binary_interface.py), compiled here with
                                    cc, with the FMU's GUID, model module and class compiled in
    binaries/win64/<id>.dll         pythonfmu 0.7's prebuilt export library, as pythonfmu ships it (no Windows
                                    build of ours yet: there a Python exception is fmi2Fatal and a logged
                                    error does not change the status, see runtime/slave.py)
    resources/slavemodule.txt       the model module's name (read by pythonfmu's win64 library)
    resources/<module>.py           one import of the model class from <module>_lib.model (pythonfmu's win64
                                    library executes this file again at every instantiation: nothing else in it)
    resources/<module>_lib/         model.py (the model script, its ``cargo_cosim.*`` imports pointing into
                                    <module>_lib), physics/ and fmi/runtime/ copied verbatim, and a private copy
                                    of pythonfmu (the authoring API the model classes subclass)

Naming (pythonfmu FMUs share one interpreter per process and Python caches modules by name): the model module
is ``cargo_cosim_<ModelIdentifier>_<digest10>`` and everything it imports lives under
``cargo_cosim_<ModelIdentifier>_<digest10>_lib``, where digest10 starts the SHA-256 of all bundled sources. Two
FMUs, or two builds of one FMU from different sources, therefore never share a module, and none of them can
shadow the installed ``cargo_cosim`` or ``pythonfmu`` (the bundle imports its own copy of pythonfmu; nothing
with a common name sits on the ``sys.path`` entry that the binary adds for the resources folder while it imports).

We package ourselves instead of calling ``pythonfmu.FmuBuilder``: its builder puts ``resources/pythonfmu`` on
the host's path, leaves the script folder on ``sys.path`` and the module in ``sys.modules`` of the building
process, and writes a zip with build-time timestamps. Here the same sources give a byte-identical FMU.
"""

from __future__ import annotations

import ast
import hashlib
import importlib
import io
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import zipfile
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Tuple
from xml.dom.minidom import parseString
from xml.etree.ElementTree import tostring

import pythonfmu

from .. import __version__ as CARGO_COSIM_VERSION
from ..errors import FmuBuildError

PACKAGE_DIR = Path(__file__).resolve().parents[1]  # src/cargo_cosim
REPO_DIR = PACKAGE_DIR.parents[1]  # the source checkout (the CLI's default; a non-editable install has no models/)
MODELS_DIR = REPO_DIR / "models"  # one folder per model: models/<Model>/<Model>.py, its C sources, README.md
DEFAULT_OUT_DIR = MODELS_DIR / "build"
MODELS: Tuple[str, ...] = ("RoadProfile", "VehicleSuspension", "CargoSecuring", "CargoSecuring6DOF", "DrivingManoeuvre")

PHYSICS_DIR = PACKAGE_DIR / "physics"
RUNTIME_DIR = PACKAGE_DIR / "fmi" / "runtime"
BINARY_DIR = PACKAGE_DIR / "fmi" / "binary"  # the linux64 FMI 2.0 binary: cargo_fmi2.h and its sources
PYTHONFMU_DIR = Path(pythonfmu.__file__).resolve().parent
PYTHONFMU_WIN64 = PYTHONFMU_DIR / "resources" / "binaries" / "win64" / "pythonfmu-export.dll"
# pythonfmu versions the FMUs are built with (pyproject.toml says the same): the Fmi2Slave authoring API and
# modelDescription writer the runtime subclasses, and the win64 library shipped as is
PYTHONFMU_RANGE = ((0, 7, 0), (0, 8, 0))
FORMAT_VERSION = "cargo-cosim-fmu-build/2"  # bump when the layout below changes
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_ALLOWED_IMPORTS = ("cargo_cosim.physics", "cargo_cosim.fmi.runtime")
_BUILD_LOCK = threading.Lock()



def model_script_path(models_dir: Path, model: str) -> Path:
    """The pythonfmu FMU script of ``model``: ``models_dir/<Model>/<Model>.py``."""
    return Path(models_dir) / model / f"{model}.py"


def model_scripts(models_dir: Path = MODELS_DIR) -> Dict[str, Path]:
    """``{model identifier: models/<id>/<id>.py}`` for every model of ``MODELS``; raises FmuBuildError if one is
    missing."""
    scripts = {name: model_script_path(models_dir, name) for name in MODELS}
    missing = [str(p) for p in scripts.values() if not p.is_file()]
    if missing:
        raise FmuBuildError(f"model scripts not found: {', '.join(missing)} (build from a source checkout)")
    return scripts


# ---------------------------------------------------------------------------------------------- sources
def _python_files(folder: Path) -> List[Path]:
    return sorted(p for p in folder.rglob("*.py") if "__pycache__" not in p.parts)


def _bundle_files() -> List[Tuple[str, Path]]:
    """(archive path under <lib>/, source file) of everything bundled next to the model script."""
    files = [(f"physics/{p.relative_to(PHYSICS_DIR).as_posix()}", p) for p in _python_files(PHYSICS_DIR)]
    files += [(f"fmi/runtime/{p.relative_to(RUNTIME_DIR).as_posix()}", p) for p in _python_files(RUNTIME_DIR)]
    files += [(f"_pythonfmu/{p.name}", p) for p in sorted(PYTHONFMU_DIR.glob("*.py"))]
    return files


def source_digest(model_script: Path) -> str:
    """SHA-256 (hex) of everything that determines the FMU: script, bundled sources, binary sources, versions."""
    h = hashlib.sha256()

    def add(label: str, data: bytes) -> None:
        h.update(f"{label}\0{len(data)}\0".encode())
        h.update(data)

    add("format", FORMAT_VERSION.encode())
    add("cargo_cosim", CARGO_COSIM_VERSION.encode())
    add("pythonfmu", pythonfmu.__version__.encode())
    add(f"script:{Path(model_script).name}", Path(model_script).read_bytes())
    for arcname, path in _bundle_files():
        add(arcname, path.read_bytes())
    for source in sorted(BINARY_DIR.glob("*.[ch]")):
        add(f"binary:{source.name}", source.read_bytes())
    if PYTHONFMU_WIN64.is_file():
        add("binary:win64/pythonfmu-export.dll", PYTHONFMU_WIN64.read_bytes())
    return h.hexdigest()


def check_pythonfmu(version: Optional[str] = None) -> None:
    """Refuse a pythonfmu outside :data:`PYTHONFMU_RANGE` (one line: what is installed, what is needed);
    ``version`` defaults to the installed one."""
    version = pythonfmu.__version__ if version is None else version
    low, high = PYTHONFMU_RANGE
    parts = re.match(r"(\d+)\.(\d+)\.(\d+)", version)
    found = tuple(int(p) for p in parts.groups()) if parts else None
    if found is None or not low <= found < high:
        need = f">={'.'.join(map(str, low))},<{'.'.join(map(str, high[:2]))}"
        raise FmuBuildError(f"pythonfmu {version} is installed at {PYTHONFMU_DIR}; the FMUs are built against "
                            f"pythonfmu{need} (its authoring API and win64 binary): "
                            f"python3 -m pip install 'pythonfmu{need}'")


def module_names(model_identifier: str, digest: str) -> Tuple[str, str]:
    """(model module, bundle package) names of an FMU: unique per model and per source digest."""
    module = f"cargo_cosim_{model_identifier}_{digest[:10]}"
    return module, f"{module}_lib"


def rewrite_imports(source: str, filename: str, bundle: str, private_pythonfmu: str) -> str:
    """Point ``cargo_cosim.physics``/``cargo_cosim.fmi.runtime`` and ``pythonfmu`` imports at the bundle.

    Only ``from cargo_cosim.X import ...`` / ``import cargo_cosim.X as y`` of the bundled subpackages are
    allowed (anything else in ``cargo_cosim`` is not shipped in the FMU); the rewrite touches import lines only.
    """
    tree = ast.parse(source, filename=filename)
    lines = source.splitlines(keepends=True)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
            for alias in node.names:
                if alias.name.split(".")[0] in ("cargo_cosim", "pythonfmu") and "." in alias.name and not alias.asname:
                    raise FmuBuildError(f"{filename}:{node.lineno}: write 'import {alias.name} as ...' "
                                        "or a from-import")
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            if top == "cargo_cosim":
                if not any(name == p or name.startswith(p + ".") for p in _ALLOWED_IMPORTS):
                    raise FmuBuildError(f"{filename}:{node.lineno}: imports {name}, which is not bundled into the "
                                        f"FMU (allowed: {', '.join(_ALLOWED_IMPORTS)})")
            elif top != "pythonfmu":
                continue
            for i in range(node.lineno - 1, node.end_lineno):
                lines[i] = re.sub(r"\bcargo_cosim(?=\.)", bundle, lines[i])
                lines[i] = re.sub(r"(?<![\w.])pythonfmu\b", private_pythonfmu, lines[i])
    return "".join(lines)


def _check_relative_only(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        for name in names:
            if name.split(".")[0] == "cargo_cosim":
                raise FmuBuildError(f"{path}:{node.lineno}: absolute import of {name}; the physics layer and the "
                                    f"FMU runtime must use relative imports (they are bundled under another name)")


# ---------------------------------------------------------------------------------------------- staging
def _stage(model_script: Path, stage: Path, digest: str) -> Tuple[str, str]:
    model_identifier = model_script.stem
    module, bundle = module_names(model_identifier, digest)
    private_pythonfmu = f"{bundle}._pythonfmu"
    root = stage / bundle
    for arcname, path in _bundle_files():
        target = root / arcname
        target.parent.mkdir(parents=True, exist_ok=True)
        if arcname.startswith("_pythonfmu/"):
            shutil.copyfile(path, target)  # pythonfmu uses relative imports only
            continue
        _check_relative_only(path) if arcname.startswith("physics/") else None
        text = path.read_text(encoding="utf-8")
        if arcname.startswith("fmi/runtime/"):
            text = rewrite_imports(text, str(path), bundle, private_pythonfmu)
        target.write_text(text, encoding="utf-8")
    (root / "__init__.py").write_text(
        f'"""Private copy of the cargo-cosim physics and FMU runtime inside the {model_identifier} FMU."""\n\n'
        f'__version__ = "{CARGO_COSIM_VERSION}"\nSOURCE_DIGEST = "{digest}"\n', encoding="utf-8")
    (root / "fmi" / "__init__.py").write_text('"""FMU runtime (bundled)."""\n', encoding="utf-8")
    script = rewrite_imports(model_script.read_text(encoding="utf-8"), str(model_script), bundle, private_pythonfmu)
    (root / "model.py").write_text(script, encoding="utf-8")
    # pythonfmu's binary executes this module once more at every fmi2Instantiate to find the class, and then
    # Py_DECREFs the module's dict, which it only borrowed: the module is one import (no copy of the class is
    # made) and gives the dict that reference first (fmi/runtime/slave.py, _release_find_class_leak)
    (stage / f"{module}.py").write_text(
        f'"""The {model_identifier} FMU\'s model module: its class lives in {bundle}.model.\n\n'
        f'pythonfmu 0.7\'s binary executes this file again at every fmi2Instantiate (findClass) and then releases a\n'
        f'reference to this module\'s dict that it never took: the reference is taken here first, by the same\n'
        f'execution. See _release_find_class_leak in {bundle}.fmi.runtime.slave.\n"""\n\n'
        f'import ctypes as _ctypes\n\n'
        f'_ctypes.pythonapi.Py_IncRef(_ctypes.py_object(globals()))\n\n'
        f'from {bundle}.model import {model_identifier}  # noqa: E402,F401\n', encoding="utf-8")
    (stage / "slavemodule.txt").write_text(module, encoding="utf-8")
    return module, bundle


def _model_description(stage: Path, module: str, bundle: str, model_identifier: str) -> bytes:
    """Import the staged model exactly as the FMU will, write its description, and forget the modules again."""
    saved_path = list(sys.path)
    before = set(sys.modules)
    sys.path.insert(0, str(stage))
    try:
        importlib.invalidate_caches()
        mod = importlib.import_module(module)
        cls = getattr(mod, model_identifier, None)
        if cls is None:
            raise FmuBuildError(f"{model_identifier}.py defines no class {model_identifier} (the class name is the "
                                f"model identifier and must equal the file name)")
        instance = cls.fmi2_instantiate("build", str(stage), False)  # as the FMU binary builds it
        if instance.modelName != model_identifier:
            raise FmuBuildError(f"{model_identifier}.py: modelName {instance.modelName!r} != {model_identifier!r}")
        xml = parseString(tostring(instance.to_xml(), "UTF-8")).toprettyxml(encoding="UTF-8")
    finally:
        sys.path[:] = saved_path
        for name in set(sys.modules) - before:
            if name == module or name == bundle or name.startswith(bundle + "."):
                del sys.modules[name]
    return xml


def _compile_binary(out_file: Path, guid: str, module: str, model_identifier: str) -> None:
    """Our FMI 2.0 binary for this FMU (binary/), with its GUID (``fmi2Instantiate`` refuses any other, FMI 2.0.4
    section 2.1.5), its model module and its class compiled in."""
    include = Path(importlib.import_module("fmpy").__file__).resolve().parent / "c-code"
    cc = os.environ.get("CC", "cc")
    defines = {"CARGO_COSIM_GUID": guid, "CARGO_COSIM_MODEL_MODULE": module,
               "CARGO_COSIM_MODEL_IDENTIFIER": model_identifier}
    cmd = [cc, "-O2", "-shared", "-fPIC", f"-I{include}", *(f'-D{k}="{v}"' for k, v in defines.items()),
           "-o", str(out_file), *(str(p) for p in sorted(BINARY_DIR.glob("*.c"))), "-ldl", "-lpthread"]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except FileNotFoundError:
        raise FmuBuildError(f"no C compiler {cc!r} to build the FMU binary (set CC)") from None
    if done.returncode != 0:
        raise FmuBuildError(f"compiling the FMU binary failed: {' '.join(cmd)}\n{done.stderr}")


def _write_zip(target: Path, entries: Iterable[Tuple[str, bytes]]) -> None:
    """Reproducible zip: sorted entries, fixed timestamps and permissions."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as zf:
        for arcname, data in sorted(entries):
            info = zipfile.ZipInfo(arcname, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if arcname.startswith("binaries/") else 0o644) << 16
            zf.writestr(info, data)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    tmp.write_bytes(buffer.getvalue())
    os.replace(tmp, target)


def build_fmu(model_script: Path, out_dir: Path) -> Path:
    """Build ``<out_dir>/<ModelIdentifier>.fmu`` from ``model_script`` (its stem is the model identifier)."""
    model_script = Path(model_script).resolve()
    if not model_script.is_file():
        raise FmuBuildError(f"model script not found: {model_script}")
    check_pythonfmu()
    model_identifier = model_script.stem
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    digest = source_digest(model_script)
    with _BUILD_LOCK, tempfile.TemporaryDirectory(prefix=f"cargo_cosim_build_{model_identifier}_") as tmp:
        stage = Path(tmp) / "resources"
        stage.mkdir()
        module, bundle = _stage(model_script, stage, digest)
        description = _model_description(stage, module, bundle, model_identifier)
        binary = Path(tmp) / "binary.so"
        guid = re.search(rb'\sguid="([^"]+)"', description)
        if guid is None:  # pragma: no cover - _model_description always writes one
            raise FmuBuildError(f"{model_identifier}: the modelDescription has no guid")
        _compile_binary(binary, guid.group(1).decode("ascii"), module, model_identifier)
        entries = [("modelDescription.xml", description),
                   (f"binaries/linux64/{model_identifier}.so", binary.read_bytes())]
        if PYTHONFMU_WIN64.is_file():
            entries.append((f"binaries/win64/{model_identifier}.dll", PYTHONFMU_WIN64.read_bytes()))
        for path in sorted(stage.rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts:
                entries.append((f"resources/{path.relative_to(stage).as_posix()}", path.read_bytes()))
        target = out_dir / f"{model_identifier}.fmu"
        _write_zip(target, entries)
    return target


def build_all(out_dir: Optional[Path] = None, models_dir: Path = MODELS_DIR) -> Dict[str, Path]:
    """Build every model of ``MODELS`` into ``out_dir`` (default models/build)."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT_DIR
    return {name: build_fmu(script, out) for name, script in model_scripts(models_dir).items()}


def build_digest(models_dir: Path = MODELS_DIR) -> str:
    """One digest over the sources of every FMU of ``MODELS`` (for caches of built FMUs, e.g. the test fixture)."""
    h = hashlib.sha256()
    for name, script in model_scripts(models_dir).items():
        h.update(f"{name}={source_digest(script)}\n".encode())
    return h.hexdigest()
