"""Unpacked FMUs, cached by content hash so that repeated runs skip the unzip.

An .fmu is extracted with :func:`fmpy.extract` once into ``<cache>/fmu/<sha256 of the file>/`` (atomically: into
a temporary sibling folder, then renamed) and reused by every instance and every later run. The cache folder is
``$CARGO_COSIM_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/cargo-cosim`` or ``~/.cache/cargo-cosim``.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Dict

from ..errors import SspError

_HASH_CHUNK_BYTES = 1 << 20


def cache_root() -> Path:
    env = os.environ.get("CARGO_COSIM_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "cargo-cosim"


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(_HASH_CHUNK_BYTES), b""):
            digest.update(chunk)
    return digest.hexdigest()


def unpacked_fmu(fmu_path: Path, memo: Dict[Path, Path] | None = None) -> Path:
    """The folder holding ``fmu_path`` unpacked (an existing folder is returned as is)."""
    fmu_path = Path(fmu_path)
    if memo is not None and fmu_path in memo:
        return memo[fmu_path]
    if fmu_path.is_dir():
        if not (fmu_path / "modelDescription.xml").is_file():
            raise SspError(f"{fmu_path}: folder is not an unpacked FMU (no modelDescription.xml)")
        folder = fmu_path
    elif not fmu_path.is_file():
        raise SspError(f"{fmu_path}: FMU file not found")
    else:
        folder = cache_root() / "fmu" / file_sha256(fmu_path)
        if not (folder / "modelDescription.xml").is_file():
            if folder.exists():  # an unpack that was interrupted before the rename cannot be: only a damaged cache
                shutil.rmtree(folder, ignore_errors=True)
            try:
                folder.parent.mkdir(parents=True, exist_ok=True)
                staging = Path(tempfile.mkdtemp(prefix=".unpack-", dir=folder.parent))
            except OSError as exc:
                raise SspError(f"{fmu_path}: cannot unpack it into the FMU cache {folder.parent}: "
                               f"{exc.strerror or exc} (set CARGO_COSIM_CACHE_DIR to a writable folder)") from None
            try:
                from fmpy import extract

                extract(str(fmu_path), str(staging))
            except Exception as exc:  # a broken zip or an unsafe entry name: say which file
                shutil.rmtree(staging, ignore_errors=True)
                raise SspError(f"{fmu_path}: cannot unpack FMU: {exc}") from None
            try:
                os.replace(staging, folder)
            except OSError:  # another process won the race: its folder is as good as ours
                shutil.rmtree(staging, ignore_errors=True)
    if memo is not None:
        memo[fmu_path] = folder
    return folder
