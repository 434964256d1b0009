"""Archive unpacking: content-hash cache, concurrent unpacking, limits; writing and packing round trips."""

from __future__ import annotations

import io
import multiprocessing
import zipfile
from pathlib import Path

import pytest

from cargo_cosim.errors import SspArchiveError, SspError
from cargo_cosim.ssp import ArchiveLimits, load_system, pack_system, read_ssd, read_ssv, unpack_ssp
from cargo_cosim.ssp.archive import cache_root
from cargo_cosim.ssp.writer import ssd_to_xml, ssv_to_xml

from support.ssp_toys import connector, real, ssd, ssv, units_xml

SYSTEM = ssd('<ssd:System name="top"><ssd:Elements><ssd:Component name="src" source="resources/Source.fmu">'
             f'<ssd:Connectors>{connector("y", "output", unit="mm")}</ssd:Connectors></ssd:Component>'
             '<ssd:Component name="sink" source="resources/Sink.fmu">'
             f'<ssd:Connectors>{connector("u", "input", unit="m")}</ssd:Connectors></ssd:Component>'
             '</ssd:Elements><ssd:Connections><ssd:Connection startElement="src" startConnector="y" '
             'endElement="sink" endConnector="u"/></ssd:Connections></ssd:System>' + units_xml("m", "mm"))


def packed(toy_dir: Path, out: Path) -> Path:
    src = toy_dir / "src"
    (src / "resources").mkdir(parents=True)
    (src / "SystemStructure.ssd").write_text(SYSTEM)
    (src / "variant.ssd").write_text(SYSTEM.replace('name="toy"', 'name="toy-variant"'))
    (src / "resources" / "set.ssv").write_text(ssv("set", real("sink.p", 2.0)))
    fmus = {"Source.fmu": toy_dir / "resources" / "Source.fmu", "Sink.fmu": toy_dir / "resources" / "Sink.fmu"}
    return pack_system(src, fmus, out)


def test_pack_layout_and_load(toy_dir, tmp_path):
    out = packed(toy_dir, tmp_path / "build" / "system.ssp")
    with zipfile.ZipFile(out) as zf:
        assert sorted(zf.namelist()) == ["SystemStructure.ssd", "resources/Sink.fmu", "resources/Source.fmu",
                                         "resources/set.ssv", "variant.ssd"]
    flat = load_system(out, parameter_set="set")
    assert flat.connections[0].factor == pytest.approx(1e-3, rel=1e-15)
    assert flat.component("sink").start_values == {"p": 2.0}
    assert load_system(out, variant="variant").name == "toy-variant"
    # the FMU handed to the master is the packed copy inside the cache folder
    assert cache_root() in flat.component("sink").fmu_path.parents


def test_pack_is_reproducible(toy_dir, tmp_path):
    a = packed(toy_dir, tmp_path / "a.ssp").read_bytes()
    b = pack_system(toy_dir / "src", {"Source.fmu": toy_dir / "resources" / "Source.fmu",
                                      "Sink.fmu": toy_dir / "resources" / "Sink.fmu"}, tmp_path / "b.ssp")
    assert a == b.read_bytes()


def test_pack_refuses_missing_fmu_and_unpacked_sources(toy_dir, tmp_path):
    packed(toy_dir, tmp_path / "a.ssp")
    with pytest.raises(SspError, match="FMU file not found"):
        pack_system(toy_dir / "src", {"Source.fmu": tmp_path / "no.fmu"}, tmp_path / "b.ssp")
    with pytest.raises(SspError, match=r"component sources \['resources/Sink.fmu'\] are not among the packed"):
        pack_system(toy_dir / "src", {"Source.fmu": toy_dir / "resources" / "Source.fmu"}, tmp_path / "b.ssp")


def test_cache_reused_by_content_hash(toy_dir, tmp_path):
    out = packed(toy_dir, tmp_path / "system.ssp")
    first = unpack_ssp(out)
    marker = first / "marker"
    marker.write_text("still here")
    copy = tmp_path / "copy.ssp"
    copy.write_bytes(out.read_bytes())
    assert unpack_ssp(copy) == first and marker.exists()  # same content => same folder, not re-extracted
    assert first.name.startswith("v1-") and len(first.name) == 3 + 64
    assert not [p for p in first.parent.iterdir() if p.name.startswith(".tmp")]


def _unpack(path: str) -> str:
    return str(unpack_ssp(Path(path)))


def test_two_processes_unpack_at_once(toy_dir, tmp_path):
    out = packed(toy_dir, tmp_path / "system.ssp")
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        results = pool.map(_unpack, [str(out)] * 4)
    assert len(set(results)) == 1
    folder = Path(results[0])
    assert sorted(p.name for p in (folder / "resources").iterdir()) == ["Sink.fmu", "Source.fmu", "set.ssv"]
    assert not [p for p in folder.parent.iterdir() if p.name.startswith(".tmp")]


def _zip(entries) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in entries:
            zf.writestr(name, data)
    return buf.getvalue()


def test_file_count_and_total_size_limits(tmp_path):
    path = tmp_path / "many.ssp"
    path.write_bytes(_zip([("SystemStructure.ssd", SYSTEM)] + [(f"resources/{i}.txt", "x") for i in range(20)]))
    with pytest.raises(SspArchiveError, match="21 entries exceed the limit of 10"):
        unpack_ssp(path, ArchiveLimits(max_files=10))
    with pytest.raises(SspArchiveError, match="uncompressed size exceeds the limit of 100 bytes"):
        unpack_ssp(path, ArchiveLimits(max_total_bytes=100))


def test_lying_header_caught_while_extracting(tmp_path):
    # an entry whose declared size is smaller than what it inflates to (a crafted bomb)
    path = tmp_path / "lie.ssp"
    path.write_bytes(_zip([("SystemStructure.ssd", SYSTEM), ("resources/big.txt", "y" * 5000)]))
    data = bytearray(path.read_bytes())
    name = b"resources/big.txt"
    with zipfile.ZipFile(path) as zf:
        local = zf.getinfo("resources/big.txt").header_offset
    central = next(i for i in range(len(data)) if data[i:i + 4] == b"PK\x01\x02" and data[i + 46:i + 63] == name)
    # uncompressed size: offset 22 in the local file header, 24 in the central directory header -> 10 bytes
    data[local + 22:local + 26] = (10).to_bytes(4, "little")
    data[central + 24:central + 28] = (10).to_bytes(4, "little")
    path.write_bytes(bytes(data))
    # zipfile stops reading at the declared size and then fails the CRC; either way nothing is left behind
    with pytest.raises(SspArchiveError, match="inflates beyond its declared size|Bad CRC-32 for file 'resources/big"):
        unpack_ssp(path)
    assert not [p for p in cache_root().iterdir()]


def test_write_read_round_trip(toy_dir, tmp_path):
    (tmp_path / "a.ssd").write_text(SYSTEM)
    parsed = read_ssd(tmp_path / "a.ssd")
    (tmp_path / "b.ssd").write_bytes(ssd_to_xml(parsed))
    again = read_ssd(tmp_path / "b.ssd")
    assert again.system == parsed.system and again.units == parsed.units
    (tmp_path / "a.ssv").write_text(ssv("s", real("x.p", 2.5, "m"),
                                        '<ssv:Units><ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit></ssv:Units>'))
    pset = read_ssv(tmp_path / "a.ssv")
    (tmp_path / "b.ssv").write_bytes(ssv_to_xml(pset))
    assert read_ssv(tmp_path / "b.ssv").parameters == pset.parameters
