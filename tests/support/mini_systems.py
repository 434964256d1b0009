"""Flat systems of the mini FMUs (``mini_fmu_sources``): what the master tests on real pythonfmu FMUs run."""

from __future__ import annotations

from cargo_cosim.ssp.flat import DefaultExperiment, FlatComponent, FlatConnection, FlatSystem, VariableRef, VariableType


def ref(text):
    return VariableRef(*text.split(".", 1))


def gain_system(fmus, gain=3.0, fail_at=1e9, factor=1.0, offset=0.0, stop=1.0, step=0.1):
    comps = (
        FlatComponent("road", fmus["MiniRoad"], {"amplitude": 2.0, "frequency": 0.25}),
        FlatComponent("g1", fmus["MiniGain"], {"gain": gain, "fail_at": fail_at}),
        FlatComponent("g2", fmus["MiniGain"], {"gain": 1.0}),
    )
    conns = (
        FlatConnection(ref("road.z"), ref("g1.u"), factor=factor, offset=offset),
        FlatConnection(ref("g1.y"), ref("g2.u")),
        FlatConnection(ref("g1.n_out"), ref("g2.n_in"), type=VariableType.INTEGER, mapping={1: 7}),
        FlatConnection(ref("g1.b_out"), ref("g2.b_in"), type=VariableType.BOOLEAN),
    )
    return FlatSystem("mini", comps, conns, DefaultExperiment(0.0, stop, step))
