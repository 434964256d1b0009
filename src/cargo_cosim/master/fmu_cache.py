"""Unpacked FMUs, cached by content hash so that repeated runs skip the unzip.

An .fmu is extracted once into ``<cache>/fmu/<sha256 of the file>/`` and reused by every instance and every later
run; the cache (:mod:`cargo_cosim.cache`: ``$CARGO_COSIM_CACHE_DIR``, size cap with least-recently-used eviction,
locks against a concurrent eviction) holds it while this process uses it. Extraction applies the checks and limits
of an .ssp archive (:func:`cargo_cosim.ssp.archive.extract_checked`: entry count, total size, compression ratio,
no path escapes or links): an FMU over them is refused with one line (exit 2), before anything is loaded.
"""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Dict

if TYPE_CHECKING:
    from ..ssp.archive import ArchiveLimits

from .. import cache
from ..errors import SspError

_HASH_CHUNK_BYTES = 1 << 20


def cache_root() -> Path:
    return cache.cache_root()


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(_HASH_CHUNK_BYTES), b""):
            digest.update(chunk)
    return digest.hexdigest()


def unpacked_fmu(fmu_path: Path, memo: Dict[Path, Path] | None = None, limits: ArchiveLimits | None = None,
                 ) -> Path:
    """The folder holding ``fmu_path`` unpacked (an existing folder is returned as is); ``limits``: the
    :class:`~cargo_cosim.ssp.archive.ArchiveLimits` (default: those of an .ssp)."""
    from ..ssp.archive import ArchiveLimits, extract_checked  # noqa: PLC0415 - ssp.archive reads the cache settings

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
        name = file_sha256(fmu_path)
        try:
            folder = cache.use("fmu", name)
        except OSError as exc:
            raise SspError(f"{fmu_path}: cannot use the cache folder {cache.cache_root()}: {exc} "
                           f"(set CARGO_COSIM_CACHE_DIR to a writable folder)") from None
        if not (folder / "modelDescription.xml").is_file():
            if folder.exists():  # only a damaged cache has a folder without it (entries appear by rename)
                shutil.rmtree(folder, ignore_errors=True)
            try:
                staging = cache.staging_folder("fmu")
            except OSError as exc:
                raise SspError(f"{fmu_path}: cannot unpack it into the FMU cache {folder.parent}: "
                               f"{exc.strerror or exc} (set CARGO_COSIM_CACHE_DIR to a writable folder)") from None
            try:
                extract_checked(fmu_path, staging, limits or ArchiveLimits())
                if not (staging / "modelDescription.xml").is_file():
                    raise SspError(f"{fmu_path}: not an FMU (no modelDescription.xml at the archive root)")
            except BaseException:
                shutil.rmtree(staging, ignore_errors=True)
                raise
            folder = cache.commit(staging, "fmu", name)
    if memo is not None:
        memo[fmu_path] = folder
    return folder
