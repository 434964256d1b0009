"""The runtime cache (cargo_cosim.cache): FMUs unpacked with the .ssp's limits, the size cap with least-recently-used
eviction, ``cargo-cosim cache --clear``, and eviction against a concurrent process that uses an entry."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

from cargo_cosim import cache
from cargo_cosim.errors import SspArchiveError
from cargo_cosim.master.fmu_cache import file_sha256, unpacked_fmu

from support import SCRIPTS

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.fixture
def private_cache(tmp_path, monkeypatch) -> Path:
    root = tmp_path / "cache"
    monkeypatch.setenv("CARGO_COSIM_CACHE_DIR", str(root))
    monkeypatch.delenv("CARGO_COSIM_CACHE_MAX_BYTES", raising=False)
    yield root
    for key in [k for k in cache._held if k[0] == str(root)]:  # noqa: SLF001 - this process's uses end with the test
        cache.release(key[1], key[2], root)


def fake_fmu(path: Path, payload_bytes: int = 10_000, compressible: bool = False) -> Path:
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("modelDescription.xml", f"<fmiModelDescription modelName='{path.stem}'/>")
        zf.writestr("binaries/payload.bin", b"\0" * payload_bytes if compressible else os.urandom(payload_bytes))
    return path


def test_an_fmu_bomb_is_refused_in_one_line_and_leaves_nothing_behind(private_cache, tmp_path):
    bomb = fake_fmu(tmp_path / "Bomb.fmu", payload_bytes=50 * 2 ** 20, compressible=True)  # 50 MiB -> ~50 KiB
    assert bomb.stat().st_size < 200_000
    with pytest.raises(SspArchiveError) as err:
        unpacked_fmu(bomb)
    text = str(err.value)
    assert text.startswith(str(bomb)) and "compression ratio" in text and "\n" not in text
    assert not [p for p in (private_cache / "fmu").iterdir()]  # no half-unpacked folder


def test_an_fmu_with_an_escaping_entry_is_refused(private_cache, tmp_path):
    path = tmp_path / "Escape.fmu"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("modelDescription.xml", "<fmiModelDescription/>")
        zf.writestr("../../evil.so", b"x")
    with pytest.raises(SspArchiveError, match="escapes the extraction folder"):
        unpacked_fmu(path)
    assert not (tmp_path / "evil.so").exists()


def test_the_size_cap_evicts_the_least_recently_used_entry(private_cache, tmp_path, monkeypatch):
    fmus = [fake_fmu(tmp_path / f"M{i}.fmu", payload_bytes=100_000) for i in range(3)]
    names = [file_sha256(f) for f in fmus]

    def use_once(i):
        folder = unpacked_fmu(fmus[i])
        cache.release("fmu", names[i])  # as if the process that used it had ended
        return folder

    use_once(0)
    use_once(1)
    time.sleep(0.05)
    use_once(0)  # M0 is now more recent than M1
    monkeypatch.setenv("CARGO_COSIM_CACHE_MAX_BYTES", str(250_000))  # room for two entries
    use_once(2)
    left = {e.name for e in cache.entries() if e.kind == "fmu"}
    assert left == {names[0], names[2]}  # M1, the least recently used, went
    assert use_once(1).joinpath("modelDescription.xml").is_file()  # and comes back when needed


def test_an_entry_in_use_by_this_process_is_never_evicted(private_cache, tmp_path, monkeypatch):
    held = unpacked_fmu(fake_fmu(tmp_path / "Held.fmu", payload_bytes=100_000))
    monkeypatch.setenv("CARGO_COSIM_CACHE_MAX_BYTES", "1")
    unpacked_fmu(fake_fmu(tmp_path / "Other.fmu", payload_bytes=100_000))
    assert (held / "modelDescription.xml").is_file()
    removed, kept = cache.clear()
    assert not removed and len(kept) == 2


def test_the_cap_is_validated(monkeypatch):
    from cargo_cosim.errors import OptionError

    monkeypatch.setenv("CARGO_COSIM_CACHE_MAX_BYTES", "500M")
    assert cache.max_bytes() == 500 * 2 ** 20
    monkeypatch.setenv("CARGO_COSIM_CACHE_MAX_BYTES", "lots")
    with pytest.raises(OptionError, match="CARGO_COSIM_CACHE_MAX_BYTES"):
        cache.max_bytes()


@pytest.mark.slow
def test_clear_in_another_process_skips_an_entry_a_running_process_uses(private_cache, tmp_path):
    fmu = fake_fmu(tmp_path / "Shared.fmu")
    other = fake_fmu(tmp_path / "Unused.fmu")
    unpacked_fmu(other)
    cache.release("fmu", file_sha256(other))
    env = dict(os.environ, PYTHONPATH=str(SRC))
    user = subprocess.Popen([sys.executable, str(SCRIPTS / "cache_user.py"), str(fmu), "2.0"], env=env,
                            stdout=subprocess.PIPE, text=True)
    assert user.stdout.readline().strip() == "using"
    clearer = subprocess.run([sys.executable, "-c", "from cargo_cosim.cli import main; raise SystemExit(main())",
                              "cache", "--clear"], env=env, capture_output=True, text=True, timeout=60)
    assert clearer.returncode == 0 and "removed 1 entries" in clearer.stdout and "kept 1 in use" in clearer.stdout
    assert user.stdout.readline().strip() == "still there"
    assert user.wait(timeout=60) == 0
    assert [e.name for e in cache.entries()] == [file_sha256(fmu)]


@pytest.mark.slow
def test_concurrent_unpacks_of_the_same_fmu_agree(private_cache, tmp_path):
    fmu = fake_fmu(tmp_path / "Race.fmu", payload_bytes=2_000_000)
    env = dict(os.environ, PYTHONPATH=str(SRC))
    users = [subprocess.Popen([sys.executable, str(SCRIPTS / "cache_user.py"), str(fmu), "0.2"], env=env,
                              stdout=subprocess.PIPE, text=True) for _ in range(3)]
    outs = [u.communicate(timeout=60)[0].split() for u in users]
    assert all(u.returncode == 0 for u in users) and all(o[-2:] == ["still", "there"] for o in outs)
    assert len(cache.entries()) == 1 and not [p for p in (private_cache / "fmu").iterdir() if p.name.startswith(".")]
