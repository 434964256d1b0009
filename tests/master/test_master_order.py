"""Gauss-Seidel order from the connection graph (cargo_cosim.master.order), and the FMU unpack cache."""

from __future__ import annotations

import shutil

from cargo_cosim.master.fmu_cache import unpacked_fmu
from cargo_cosim.master.order import step_order, strongly_connected_components


def test_chain_is_topological_whatever_the_declaration_order():
    # 3 -> 1 -> 0 -> 2
    assert step_order(4, [(3, 1), (1, 0), (0, 2)]) == [3, 1, 0, 2]


def test_independent_components_keep_declaration_order():
    assert step_order(3, []) == [0, 1, 2]


def test_cycle_broken_at_the_member_with_fewest_inputs_from_the_cycle():
    # road 0 -> vehicle 1 (2 connections); vehicle -> cargo 2 (2); cargo -> vehicle (1): vehicle first
    conns = [(0, 1), (0, 1), (1, 2), (1, 2), (2, 1)]
    assert step_order(3, conns) == [0, 1, 2]
    # the same with the weights reversed: cargo reads one vehicle output, vehicle two cargo outputs -> cargo first
    assert step_order(3, [(0, 1), (1, 2), (2, 1), (2, 1)]) == [0, 2, 1]


def test_consumers_of_a_cycle_come_after_it():
    # 0 <-> 1 feed 2; 3 feeds 0
    order = step_order(4, [(0, 1), (1, 0), (1, 2), (3, 0)])
    assert order.index(3) < order.index(0) and order.index(1) < order.index(2) and order.index(0) < order.index(2)


def test_tarjan_finds_the_loops():
    sccs = strongly_connected_components(5, {0: {1}, 1: {2}, 2: {0}, 3: {4}})
    assert sorted(sorted(c) for c in sccs) == [[0, 1, 2], [3], [4]]


def test_unpack_cache_reuses_and_repairs(mini_fmus, tmp_path, monkeypatch):
    monkeypatch.setenv("CARGO_COSIM_CACHE_DIR", str(tmp_path / "cache"))
    folder = unpacked_fmu(mini_fmus["MiniRoad"])
    assert (folder / "modelDescription.xml").is_file() and folder.parent.parent == tmp_path / "cache"
    marker = folder / "marker"
    marker.write_text("same folder reused")
    assert unpacked_fmu(mini_fmus["MiniRoad"]) == folder and marker.is_file()
    (folder / "modelDescription.xml").unlink()  # a damaged cache entry is unpacked again
    shutil.rmtree(folder / "binaries")
    assert (unpacked_fmu(mini_fmus["MiniRoad"]) / "modelDescription.xml").is_file()
