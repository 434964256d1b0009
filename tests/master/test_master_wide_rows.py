"""Recorded FMI 3.0 Int64/UInt64 values are exact in every result: SimulationResult (``column``, ``integers``,
``cell_texts``, ``write_csv``), the CSV and MDF 4 sinks and the ``.partial`` of a killed run.

A double holds every integer only up to 2^53 (IEEE 754 binary64: a 53-bit significand), so 2^53 + 1, 2^63 - 1,
-2^63 + 1 and 2^64 - 1 are the values that show whether a recorded 64-bit value passed through a double: each
would come out as a neighbour (2^53, 2^63, -2^63, 2^64). The expected values below are Python ints (exact).

First in-memory fakes (the master's recording logic, Int64/UInt64 columns beside Float64 and Integer ones), then
``tests/support/Wide3`` (a C FMI 3.0 FMU: ``i64_out = i64_in + steps done``, ``u64_out = u64_in + steps done mod
2^64``) through ``simulate`` and the ``run_ssp`` command line.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List

import numpy as np
import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.master import Algorithm, SimulationSettings, simulate
from cargo_cosim.master.csv_sink import CsvSink, whole_rows
from cargo_cosim.master.mdf4_writer import ID_UNFINALIZED
from cargo_cosim.master.mdf_sink import Mdf4Sink
from cargo_cosim.master.sinks import BLOCK_ROWS, MemorySink, Selected
from cargo_cosim.ssp import load_system
from cargo_cosim.ssp.flat import FlatConnection, VariableRef, VariableType

from support.fake_components import FakeComponent, flat_system

ALGORITHMS = pytest.mark.parametrize("algorithm", [Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI],
                                     ids=["gauss-seidel", "jacobi"])
N_STEPS = 8
H_S = 0.125  # (a binary fraction: t_k = k h exactly)
I64_MAX, U64_MAX = 2**63 - 1, 2**64 - 1


# -- fakes -------------------------------------------------------------------------------------------------------
def _counter(n_steps: int = N_STEPS, nan_at_step: int = 0) -> FakeComponent:
    """After step k (0 before the first): x = t_k (Real; NaN after step ``nan_at_step`` if not 0), i = k
    (Integer), top = 2^63 - 1 - n + k, low = -2^63 + k, odd = 2^53 + k (Int64), u = 2^64 - 1 - n + k (UInt64):
    the last row holds 2^63 - 1 and 2^64 - 1, row 1 holds -2^63 + 1 and 2^53 + 1."""
    k = [0]

    def step(v: Dict[str, object], t: float, h: float) -> None:
        k[0] += 1
        v.update(x=t + h if k[0] != nan_at_step else float("nan"), i=k[0], top=I64_MAX - n_steps + k[0],
                 low=-2**63 + k[0], odd=2**53 + k[0], u=U64_MAX - n_steps + k[0])

    wide = {"top": VariableType.INT64, "low": VariableType.INT64, "odd": VariableType.INT64, "u": VariableType.UINT64}
    return FakeComponent("counter", outputs=["x", "i", "top", "low", "odd", "u"],
                         types={"i": VariableType.INTEGER, **wide}, step=step)


def _copy() -> FakeComponent:
    """``top_out = top_in`` and ``u_out = u_in`` as stepped on (Int64 / UInt64 inputs)."""

    def step(v: Dict[str, object], t: float, h: float) -> None:
        v.update(top_out=v["top_in"], u_out=v["u_in"])

    return FakeComponent("copy", inputs=["top_in", "u_in"], outputs=["top_out", "u_out"],
                         types={"top_in": VariableType.INT64, "top_out": VariableType.INT64,
                                "u_in": VariableType.UINT64, "u_out": VariableType.UINT64}, step=step)


def _fake_run(algorithm: Algorithm, n_steps: int = N_STEPS, **kw: object):
    components = [_counter(n_steps), _copy()]
    connections = [FlatConnection(VariableRef("counter", src), VariableRef("copy", dst), type=kind)
                   for src, dst, kind in (("top", "top_in", VariableType.INT64), ("u", "u_in", VariableType.UINT64))]
    system = flat_system(components, connections, stop=n_steps * H_S, step=H_S)
    return simulate(system, SimulationSettings(algorithm=algorithm), components=components, **kw)


def _expected(algorithm: Algorithm, n_steps: int = N_STEPS) -> Dict[str, List[int]]:
    rows = range(n_steps + 1)
    # the copy steps on the counter's value after step j = k (Gauss-Seidel: the counter steps first) or k - 1
    # (Jacobi: one step late); before the counter's first step its outputs hold 0
    j = [k if algorithm is Algorithm.GAUSS_SEIDEL else k - 1 for k in rows]
    top = [I64_MAX - n_steps + k if k else 0 for k in rows]
    u = [U64_MAX - n_steps + k if k else 0 for k in rows]
    return {"counter.i": list(rows), "counter.top": top, "counter.low": [-2**63 + k if k else 0 for k in rows],
            "counter.odd": [2**53 + k if k else 0 for k in rows], "counter.u": u,
            "copy.top_out": [top[jj] if k and jj >= 1 else 0 for k, jj in zip(rows, j)],
            "copy.u_out": [u[jj] if k and jj >= 1 else 0 for k, jj in zip(rows, j)]}


WIDE_DTYPE = {"counter.top": np.int64, "counter.low": np.int64, "counter.odd": np.int64, "counter.u": np.uint64,
              "copy.top_out": np.int64, "copy.u_out": np.uint64}


@ALGORITHMS
def test_int64_and_uint64_columns_are_exact_beside_float64_ones_in_the_result(algorithm) -> None:
    result = _fake_run(algorithm)
    assert result.error is None and len(result.time_s) == N_STEPS + 1
    expected = _expected(algorithm)
    assert expected["counter.top"][-1] == I64_MAX and expected["counter.u"][-1] == U64_MAX  # (the test's own data)
    for name, dtype in WIDE_DTYPE.items():
        column = result.column(name)
        assert column.dtype == dtype and column.tolist() == expected[name], name
        assert result.integers[name] is column
        # values: the same numbers rounded to doubles (2^63 - 1 -> 2^63), for plots and statistics
        assert result.values[:, result.names.index(name)].tolist() == [float(v) for v in expected[name]], name
    assert result.column("counter.i").dtype == np.int64 and result.column("counter.i").tolist() == expected["counter.i"]
    assert result.column("counter.x").tolist() == [k * H_S for k in range(N_STEPS + 1)]
    # a selection keeps the exact columns; a row as text has the exact integers
    picked = result.select(["counter.u", "counter.x"])
    assert picked.column("counter.u").tolist() == expected["counter.u"] and picked.integers.keys() == {"counter.u"}
    assert picked.cell_texts(N_STEPS) == (repr(N_STEPS * H_S), str(U64_MAX), repr(N_STEPS * H_S))
    assert result.cell_texts(1)[result.names.index("counter.odd") + 1] == "9007199254740993"  # 2^53 + 1


def _csv_cells(path: Path) -> Dict[str, List[str]]:
    """column name -> its cells as written (text, not parsed through a float)."""
    lines = path.read_text().splitlines()
    names = [n.strip('"') for n in lines[0].split(",")]
    rows = [line.split(",") for line in lines[1:]]
    return {name: [row[j] for row in rows] for j, name in enumerate(names)}


def _mf4(path: Path) -> Dict[str, tuple]:
    """channel name -> (samples, cn_data_type, cn_bit_count) as asammdf reads them."""
    from asammdf import MDF

    with MDF(path) as mdf:
        out = {}
        for ch in mdf.groups[0].channels:
            if ch.name != "time":
                out[ch.name] = (mdf.get(ch.name).samples, ch.data_type, ch.bit_count)
    return out


@ALGORITHMS
def test_csv_and_mf4_sinks_write_the_exact_integers(tmp_path, algorithm) -> None:
    memory = MemorySink()
    csv_path, mf4_path, picked_path = tmp_path / "r.csv", tmp_path / "r.mf4", tmp_path / "picked.csv"
    picked = ["copy.u_out", "counter.x", "counter.top"]  # another order, a Real between the Int64/UInt64 columns
    result = _fake_run(algorithm, sinks=[CsvSink(csv_path), Mdf4Sink(mf4_path), Selected(CsvSink(picked_path), picked),
                                         memory])
    assert result.error is None and result.n_rows == N_STEPS + 1
    expected = _expected(algorithm)
    cells = _csv_cells(csv_path)
    for name in WIDE_DTYPE:
        assert cells[name] == [str(v) for v in expected[name]], name
    assert cells["counter.i"] == [str(v) for v in expected["counter.i"]]
    assert [float(c) for c in cells["counter.x"]] == [k * H_S for k in range(N_STEPS + 1)]
    assert _csv_cells(picked_path) == {n: cells[n] for n in ["time", *picked]}
    # MDF 4: Int64 as signed (cn_data_type 2), UInt64 as unsigned (0) little-endian 64-bit channels (ASAM MDF 4.1.1
    # CNBLOCK cn_data_type), read back by asammdf (an independent reader)
    channels = _mf4(mf4_path)
    for name, dtype in WIDE_DTYPE.items():
        samples, data_type, bits = channels[name]
        assert (data_type, bits) == ((2 if dtype is np.int64 else 0), 64), name
        assert samples.dtype == dtype and samples.tolist() == expected[name], name
    u_index = [c.name for c in memory.columns].index("counter.u")
    assert memory.integers()[u_index].tolist() == expected["counter.u"]


def test_rows_over_several_blocks_and_a_cut_after_divergence_stay_exact(tmp_path) -> None:
    # more rows than one buffer of the master (BLOCK_ROWS): several blocks reach the sinks and the result
    n = 2 * BLOCK_ROWS + 100
    result = _fake_run(Algorithm.GAUSS_SEIDEL, n_steps=n)
    assert result.error is None and result.column("counter.top").tolist() == _expected(Algorithm.GAUSS_SEIDEL, n)[
        "counter.top"]
    result.write_csv(tmp_path / "r.csv")
    assert _csv_cells(tmp_path / "r.csv")["counter.u"] == [str(v) for v in _expected(Algorithm.GAUSS_SEIDEL, n)[
        "counter.u"]]
    # a Real that stops being finite ends the run at that row (divergence.py): the exact columns end there too
    counter = _counter(nan_at_step=3)
    system = flat_system([counter], stop=N_STEPS * H_S, step=H_S)
    cut = simulate(system, SimulationSettings(), components=[counter])
    assert cut.error is not None and "counter.x" in cut.error
    assert len(cut.time_s) == 4 and cut.column("counter.top").tolist() == _expected(Algorithm.GAUSS_SEIDEL)[
        "counter.top"][:4]


# -- Wide3 (a C FMI 3.0 FMU) ------------------------------------------------------------------------------------
SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="wide">
  <ssd:System name="wide">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="2.0" name="starts"><ssv:Parameters>
        <ssv:Parameter name="a.i64_in"><ssv:Int64 value="{i64}"/></ssv:Parameter>
        <ssv:Parameter name="a.u64_in"><ssv:UInt64 value="{u64}"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="resources/Wide3.fmu"><ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
      <ssd:Component name="b" source="resources/Wide3.fmu"><ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="i64_out" endElement="b" endConnector="i64_in"/>
      <ssd:Connection startElement="a" startConnector="u64_out" endElement="b" endConnector="u64_in"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>
</ssd:SystemStructureDescription>
'''
CONNECTORS = "".join(f'<ssd:Connector name="{n}" kind="{k}"><ssc:{t}/></ssd:Connector>' for n, k, t in (
    ("i64_in", "input", "Int64"), ("i64_out", "output", "Int64"), ("u64_in", "input", "UInt64"),
    ("u64_out", "output", "UInt64")))
WIDE3_STEP_S = 0.125


def _wide3_system(folder: Path, wide3_fmu: Path, i64: int, u64: int, stop_s: float) -> Path:
    (folder / "resources").mkdir(parents=True)
    shutil.copy(wide3_fmu, folder / "resources" / "Wide3.fmu")
    (folder / "SystemStructure.ssd").write_text(SSD.format(i64=i64, u64=u64, connectors=CONNECTORS, stop=stop_s))
    return folder


def _wide3_expected(algorithm: Algorithm, i64: int, u64: int, n_steps: int) -> Dict[str, List[int]]:
    """a: i64_out = i64_in + k after step k (0 before the first step); b steps on a's value after step j = k
    (Gauss-Seidel) or k - 1 (Jacobi), 0 before a's first step, and adds its own k (wide3.c)."""
    rows = range(n_steps + 1)
    j = [k if algorithm is Algorithm.GAUSS_SEIDEL else k - 1 for k in rows]
    a_i64 = [i64 + k if k else 0 for k in rows]
    a_u64 = [(u64 + k) % 2**64 if k else 0 for k in rows]
    return {"a.i64_out": a_i64, "a.u64_out": a_u64,
            "b.i64_out": [(a_i64[jj] if jj >= 1 else 0) + k if k else 0 for k, jj in zip(rows, j)],
            "b.u64_out": [((a_u64[jj] if jj >= 1 else 0) + k) % 2**64 if k else 0 for k, jj in zip(rows, j)]}


# (start of a.i64_in, of a.u64_in): b.i64_out / b.u64_out reach start + 2 n = 2^63 - 1 / 2^64 - 1 at the last
# row under Gauss-Seidel; 2^53 + 1 in b's last row; a.i64_out = -2^63 + k from the smallest Int64
STARTS = {"top": (I64_MAX - 2 * N_STEPS, U64_MAX - 2 * N_STEPS), "2^53+1": (2**53 + 1 - 2 * N_STEPS, 2**53 + 1),
          "bottom": (-2**63, 0)}


@ALGORITHMS
@pytest.mark.parametrize("starts", list(STARTS.values()), ids=list(STARTS))
def test_wide3_int64_and_uint64_outputs_are_recorded_exactly_in_memory_csv_and_mf4(wide3_fmu, tmp_path, algorithm,
                                                                                   starts) -> None:
    i64, u64 = starts
    folder = _wide3_system(tmp_path / "wide", wide3_fmu, i64, u64, N_STEPS * WIDE3_STEP_S)
    expected = _wide3_expected(algorithm, i64, u64, N_STEPS)
    result = simulate(load_system(folder), SimulationSettings(step_size_s=WIDE3_STEP_S, algorithm=algorithm))
    assert result.error is None and len(result.time_s) == N_STEPS + 1
    for name, values in expected.items():
        column = result.column(name)
        assert column.dtype == (np.int64 if "i64" in name else np.uint64), name
        assert column.tolist() == values, name
    # run_ssp --output: the same integers as text and as MDF 4 channels
    choice = "gauss-seidel" if algorithm is Algorithm.GAUSS_SEIDEL else "jacobi"
    for suffix in ("csv", "mf4"):
        out = tmp_path / f"r.{suffix}"
        assert run_ssp_main([str(folder), "--step-size", str(WIDE3_STEP_S), "--algorithm", choice,
                             "--output", str(out), "--quiet"]) == 0
    cells = _csv_cells(tmp_path / "r.csv")
    channels = _mf4(tmp_path / "r.mf4")
    for name, values in expected.items():
        assert cells[name] == [str(v) for v in values], name
        samples, data_type, bits = channels[name]
        assert (data_type, bits) == ((2 if "i64" in name else 0), 64) and samples.tolist() == values, name
    # the whole CSV as the in-memory result writes its rows (the two writers agree cell by cell)
    assert [tuple(row) for row in zip(*cells.values())] == [result.cell_texts(k) for k in range(N_STEPS + 1)]
    if starts == STARTS["top"] and algorithm is Algorithm.GAUSS_SEIDEL:
        assert expected["b.i64_out"][-1] == I64_MAX and expected["b.u64_out"][-1] == U64_MAX


def _wait_for(partial: Path, proc: subprocess.Popen[str], min_bytes: int) -> None:
    deadline = time.monotonic() + 120
    while not (partial.exists() and partial.stat().st_size >= min_bytes):
        assert proc.poll() is None and time.monotonic() < deadline, "no rows written"
        time.sleep(0.02)


@pytest.mark.slow
@pytest.mark.parametrize("suffix", ["csv", "mf4"])
def test_the_partial_file_of_a_killed_run_holds_the_exact_integers(wide3_fmu, tmp_path, suffix) -> None:
    # i64 beyond 2^53 all along; u64 wraps past 2^64 - 1 to 0 after 100 steps (mod 2^64, wide3.c)
    i64, u64 = 2**62 + 1, U64_MAX - 99
    folder = _wide3_system(tmp_path / "wide", wide3_fmu, i64, u64, 1e6)
    out = tmp_path / f"r.{suffix}"
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2] / "src"))
    proc = subprocess.Popen([sys.executable, "-c", "from cargo_cosim.cli import console_run_ssp as m; m()",
                             str(folder), "--step-size", "1", "--output", str(out), "--quiet"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(tmp_path / f"r.{suffix}.partial", proc, 200_000)
    proc.kill()
    proc.communicate(timeout=60)
    partial = tmp_path / f"r.{suffix}.partial"
    if suffix == "csv":
        text = whole_rows(partial.read_bytes()).decode()
        lines = text.splitlines()
        names = [n.strip('"') for n in lines[0].split(",")]
        got = {name: [int(line.split(",")[j]) for line in lines[1:]] for j, name in enumerate(names)
               if name in ("a.i64_out", "a.u64_out")}
    else:
        assert partial.read_bytes()[:8] == ID_UNFINALIZED
        got = {name: samples.tolist() for name, (samples, _, _) in _mf4(partial).items()
               if name in ("a.i64_out", "a.u64_out")}
    n_rows = len(got["a.i64_out"])
    assert n_rows > 1000
    expected = _wide3_expected(Algorithm.GAUSS_SEIDEL, i64, u64, n_rows - 1)
    assert got == {name: expected[name] for name in got}
