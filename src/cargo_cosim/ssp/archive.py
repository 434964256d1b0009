"""Safe, cached unpacking of .ssp archives.

An .ssp is a zip. Before anything is written every entry is checked: no absolute path, drive letter or
backslash-rooted name, no ``..`` component, no symbolic link (Unix mode in ``external_attr``), at most
:attr:`ArchiveLimits.max_files` entries, at most :attr:`ArchiveLimits.max_total_bytes` uncompressed in total and
no entry whose compression ratio exceeds :attr:`ArchiveLimits.max_ratio` (zip bombs). The byte counts are enforced
again while extracting (a lying header cannot get past them).

The same checks and limits apply to every FMU unpacked from it (:func:`extract_checked`, used by
:mod:`cargo_cosim.master.fmu_cache`): an FMU is a zip inside the zip, so the .ssp's own ratio check cannot see a
bomb in it.

Cache (:mod:`cargo_cosim.cache`: size cap, least-recently-used eviction, locks): the archive is unpacked once to
``<cache>/ssp/v1-<sha256 of the archive>`` (``$CARGO_COSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/cargo-cosim``,
default ``~/.cache/cargo-cosim``) and reused. Two processes unpacking the same archive at once each extract into
their own temporary folder beside it and rename it into place; the rename is atomic, the loser deletes its copy
and uses the winner's. A folder at the final name is therefore always complete, and it is not evicted while a
process uses it.
"""

from __future__ import annotations

import hashlib
import shutil
import stat
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from .. import cache
from ..errors import SspArchiveError, SspError

__all__ = ["ArchiveLimits", "cache_root", "unpack_ssp", "check_members", "extract_checked"]

#: Bump when the layout of the cache changes, so old caches are not reused.
_CACHE_FORMAT = "v1"


@dataclass(frozen=True)
class ArchiveLimits:
    max_files: int = 10_000
    max_total_bytes: int = 2 * 1024**3
    #: Compression ratio above which an entry larger than ``ratio_min_bytes`` counts as a zip bomb.
    max_ratio: float = 200.0
    ratio_min_bytes: int = 1024 * 1024


def cache_root() -> Path:
    """The folder of the unpacked archives (``ssp`` in the cache of :mod:`cargo_cosim.cache`)."""
    return cache.cache_root() / "ssp"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def check_members(zf: zipfile.ZipFile, origin: Path, limits: ArchiveLimits) -> None:
    """Raise :class:`SspArchiveError` for the first unsafe entry of ``zf``."""
    infos = zf.infolist()
    if len(infos) > limits.max_files:
        raise SspArchiveError(f"{origin}: {len(infos)} entries exceed the limit of {limits.max_files} (zip bomb?)")
    total = 0
    seen = set()
    for info in infos:
        name = info.filename
        pure = PurePosixPath(name.replace("\\", "/"))
        if (name.startswith(("/", "\\")) or pure.is_absolute() or (len(name) > 1 and name[1] == ":")
                or ".." in pure.parts):
            raise SspArchiveError(f"{origin}: entry {name!r} escapes the extraction folder")
        mode = info.external_attr >> 16
        if stat.S_ISLNK(mode):
            raise SspArchiveError(f"{origin}: entry {name!r} is a symbolic link (not allowed)")
        if info.flag_bits & 0x1:
            raise SspArchiveError(f"{origin}: entry {name!r} is encrypted")
        key = str(pure).lower()
        if key in seen:
            raise SspArchiveError(f"{origin}: entry {name!r} occurs twice")
        seen.add(key)
        total += info.file_size
        if total > limits.max_total_bytes:
            raise SspArchiveError(f"{origin}: uncompressed size exceeds the limit of {limits.max_total_bytes} bytes "
                                  "(zip bomb?)")
        if info.file_size > limits.ratio_min_bytes:
            ratio = info.file_size / max(info.compress_size, 1)
            if ratio > limits.max_ratio:
                raise SspArchiveError(f"{origin}: entry {name!r} has compression ratio {ratio:.0f} > "
                                      f"{limits.max_ratio:.0f} (zip bomb?)")


def _extract(zf: zipfile.ZipFile, dest: Path, origin: Path, limits: ArchiveLimits) -> None:
    written = 0
    root = dest.resolve()
    for info in zf.infolist():
        target = (dest / info.filename.replace("\\", "/")).resolve()
        if target != root and root not in target.parents:
            raise SspArchiveError(f"{origin}: entry {info.filename!r} escapes the extraction folder")
        if info.is_dir():
            target.mkdir(parents=True, exist_ok=True)
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        with zf.open(info) as src, open(target, "wb") as out:
            entry_bytes = 0
            for chunk in iter(lambda: src.read(1 << 16), b""):
                entry_bytes += len(chunk)
                written += len(chunk)
                if entry_bytes > info.file_size or written > limits.max_total_bytes:
                    raise SspArchiveError(f"{origin}: entry {info.filename!r} inflates beyond its declared size "
                                          "or the total limit (zip bomb?)")
                out.write(chunk)


def extract_checked(path: Path, dest: Path, limits: ArchiveLimits = ArchiveLimits()) -> None:
    """Extract the zip at ``path`` (an FMU, say) into the existing folder ``dest`` with the checks and limits of
    an .ssp (module doc); :class:`SspArchiveError` naming ``path`` for a bad or unsafe archive."""
    path = Path(path)
    if not zipfile.is_zipfile(path):
        raise SspArchiveError(f"{path}: not a zip archive")
    try:
        with zipfile.ZipFile(path) as zf:
            check_members(zf, path, limits)
            _extract(zf, dest, path, limits)
    except zipfile.BadZipFile as exc:
        raise SspArchiveError(f"{path}: corrupt zip archive: {exc}") from None
    except OSError as exc:
        raise SspArchiveError(f"{path}: cannot unpack into {dest}: {exc}") from None


def unpack_ssp(path: Path, limits: ArchiveLimits = ArchiveLimits()) -> Path:
    """Unpack the .ssp at ``path`` (checked, cached by content hash) and return the extraction folder."""
    path = Path(path)
    if not path.exists():
        raise SspError(f"{path}: file not found")
    if not path.is_file():
        raise SspArchiveError(f"{path}: not a file")
    if not zipfile.is_zipfile(path):
        raise SspArchiveError(f"{path}: not a zip archive (an .ssp must be a zip file)")
    digest = _sha256(path)
    name = f"{_CACHE_FORMAT}-{digest}"
    root = cache_root()
    try:
        final = cache.use("ssp", name)  # held until exit: not evicted while this process uses it
    except OSError as exc:
        raise SspArchiveError(f"{path}: cannot create the unpack cache folder {root}: {exc} "
                              "(set CARGO_COSIM_CACHE_DIR to a writable folder)") from None
    if final.is_dir():
        return final
    try:
        with zipfile.ZipFile(path) as zf:
            check_members(zf, path, limits)
            if "SystemStructure.ssd" not in zf.namelist():
                raise SspArchiveError(f"{path}: SystemStructure.ssd missing at the archive root")
            try:
                tmp = cache.staging_folder("ssp")
            except OSError as exc:
                raise SspArchiveError(f"{path}: cannot create the unpack cache folder {root}: {exc} "
                                      "(set CARGO_COSIM_CACHE_DIR to a writable folder)") from None
            try:
                _extract(zf, tmp, path, limits)
                final = cache.commit(tmp, "ssp", name)
            except BaseException:
                shutil.rmtree(tmp, ignore_errors=True)
                raise
    except (zipfile.BadZipFile, zlib.error, EOFError) as exc:  # bad directory; bad deflate data; truncated entry
        raise SspArchiveError(f"{path}: corrupt zip archive: {exc}") from None
    return final
