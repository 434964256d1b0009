"""The per-component-kind post-processing hook (report/postprocess.py) and the cargo product's securing one
(cargo/postprocess.py): ``run_ssp`` names no product; a system it knows nothing about gets the generic summary,
and a registered post-processor is asked about every component and its finding printed."""

from __future__ import annotations

import shutil
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Mapping, Optional, Tuple

import numpy as np
import pytest

from cargo_cosim.cargo.postprocess import SecuringPostProcessor, platform_column
from cargo_cosim.cargo.verdict import SECURING_VARIABLES
from cargo_cosim.cli import run_ssp_main
from cargo_cosim.master.component import Component
from cargo_cosim.master.sinks import MemorySink
from cargo_cosim.report import postprocess
from cargo_cosim.report.postprocess import Attachment, Finding, attach_all
from cargo_cosim.ssp.flat import FlatSystem

from support.fake_components import FakeComponent, flat_system
from support.mini_systems import road_gain_ssd

SECURING_OUTPUTS = list(SECURING_VARIABLES) + ["F_platform"]


def run_cli(capsys: pytest.CaptureFixture[str], *argv: object) -> Tuple[int, str, str]:
    code = run_ssp_main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@contextmanager
def registered(post_processor: postprocess.PostProcessor) -> Iterator[None]:
    """``post_processor`` registered for the ``with`` block (the registry is process-wide)."""
    postprocess.register(post_processor)
    try:
        yield
    finally:
        postprocess.unregister(post_processor.kind)


def _securing(name: str = "cargo") -> FakeComponent:
    return FakeComponent(name, inputs=["z_platform"], outputs=SECURING_OUTPUTS, parameters={"strength": 24.5e3})


def test_securing_post_processor_records_the_verdict_columns_and_the_platform_output() -> None:
    cargo, vehicle = _securing(), FakeComponent("vehicle", outputs=["z_platform"])
    system = flat_system([vehicle, cargo], [("vehicle.z_platform", "cargo.z_platform")])
    attachment = SecuringPostProcessor().attach(system, cargo)
    assert attachment is not None and attachment.component == "cargo"
    # the verdict's variables and the output that feeds z_platform unchanged (under Jacobi the input lags it)
    assert attachment.record == tuple(f"cargo.{v}" for v in SECURING_VARIABLES) + ("vehicle.z_platform",)
    assert attachment.snapshot == ("cargo.strength",)  # only the calculated parameters the component has
    assert SecuringPostProcessor().attach(system, vehicle) is None


def test_platform_column_is_the_input_itself_when_the_connection_converts() -> None:
    cargo, vehicle = _securing(), FakeComponent("vehicle", outputs=["z_platform"])
    scaled = flat_system([vehicle, cargo], [("vehicle.z_platform", "cargo.z_platform", 1e-3, 0.0)])
    assert platform_column(scaled, cargo) == "cargo.z_platform"
    unconnected = FakeComponent("cargo", outputs=SECURING_OUTPUTS)  # no z_platform at all
    assert platform_column(flat_system([unconnected]), unconnected) is None


def test_attach_all_asks_every_post_processor_about_every_component_in_order() -> None:
    asked: list[str] = []

    class Counting:
        kind = "test-counting"

        def attach(self, system: FlatSystem, component: Component) -> Optional[Attachment]:
            asked.append(component.name)
            return Attachment(component.name, (), (), MemorySink(), lambda snapshot, stop: None)

    a, b, cargo = FakeComponent("a", outputs=["y"]), FakeComponent("b", outputs=["y"]), _securing()
    with registered(Counting()):
        attachments = attach_all(flat_system([a, cargo, b]), [a, cargo, b])
    assert asked == ["a", "cargo", "b"]
    kinds = [(x.component, isinstance(x.sink, MemorySink)) for x in attachments]
    # components in system order; for each, the post-processors in registration order (the cargo one first)
    assert kinds == [("a", True), ("cargo", False), ("cargo", True), ("b", True)]


class _Gains:
    """A third party's post-processor: on every component with an output ``y``, its largest value."""

    kind = "test-gains"

    def attach(self, system: FlatSystem, component: Component) -> Optional[Attachment]:
        if "y" not in component.variables:
            return None
        sink = MemorySink()
        name = f"{component.name}.y"

        def finish(snapshot: Mapping[str, float], stop_time_s: Optional[float]) -> Optional[Finding]:
            _, values = sink.arrays()
            column = [c.name for c in sink.columns].index(name)
            return Finding(f"largest {name}: {np.max(values[:, column]):.3g} (until t = {stop_time_s:g} s)")

        return Attachment(component.name, (name,), (), sink, finish)


@pytest.fixture
def mini_system(mini_fmus: Mapping[str, Path], tmp_path: Path) -> Path:
    """The road-gain SSD of the mini FMUs (a third party's system) with its FMUs, in a folder."""
    folder = tmp_path / "third-party"
    (folder / "resources").mkdir(parents=True)
    (folder / "SystemStructure.ssd").write_text(road_gain_ssd("third-party"))
    for name in ("MiniRoad", "MiniGain"):
        shutil.copy(mini_fmus[name], folder / "resources" / f"{name}.fmu")
    return folder


def test_unknown_system_runs_with_the_generic_summary(mini_system: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_cli(capsys, mini_system, "--step-size", "0.1")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("third-party: gauss-seidel, h = 0.1 s, t = 0 .. 1 s, 11 rows")
    assert lines[1].split() == ["output", "unit", "min", "max", "rms", "/", "on"]
    assert [line.split()[0] for line in lines[2:]] == ["road.z", "road.dz", "gain.y", "gain.n_out", "gain.b_out"]
    assert "cargo securing" not in out and "verdict" not in out


def test_a_registered_post_processor_is_asked_and_its_finding_printed(mini_system: Path,
                                                                     capsys: pytest.CaptureFixture[str]) -> None:
    with registered(_Gains()):
        code, out, err = run_cli(capsys, mini_system, "--step-size", "0.1", "--record", "road.z")
    assert code == 0, err
    # it saw gain.y although the user recorded road.z only: recorded for it, not shown in the table
    assert [line.split()[0] for line in out.splitlines()[2:3]] == ["road.z"]
    assert out.splitlines()[-1].startswith("largest gain.y: ") and out.splitlines()[-1].endswith("(until t = 1 s)")
