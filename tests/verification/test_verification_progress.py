"""verify's progress: each run reported while a section runs, each failing row's reason on the console."""

from __future__ import annotations

from cargo_cosim.verification import progress
from cargo_cosim.verification.rows import abs_row
from cargo_cosim.verification.suite import Section, _guard


def test_steps_reach_the_listener_with_their_outcome():
    seen = []
    with progress.listening(lambda label, seconds, ok: seen.append((label, ok, seconds >= 0.0))):
        with progress.step("first"):
            pass
        try:
            with progress.step("second"):
                raise RuntimeError("boom")
        except RuntimeError:
            pass
    with progress.step("unheard"):  # no listener: nothing recorded, nothing fails
        pass
    assert seen == [("first", True, True), ("second", False, True)]


def test_section_prints_each_run_and_each_failing_row_with_its_reason():
    lines = []
    section = Section(key="k", title="9. Toy", description="")

    def body():
        with progress.step("run_ssp toy, 1 s"):
            section.rows.append(abs_row("k", "toolA", "z", 1.0, 1.0, 0.1))
            section.rows.append(abs_row("k", "toolB", "w", 2.0, 1.0, 0.1, note="host X returned garbage"))

    _guard(section, body, lines.append)
    assert lines[0] == "[verify] 9. Toy ..."
    assert lines[1].startswith("[verify]   run_ssp toy, 1 s: ") and lines[1].endswith(" s")
    assert lines[2].startswith("[verify] 9. Toy: 1/2 rows pass")
    assert lines[3] == "[verify]   FAILED toolB: w: host X returned garbage"
    assert len(lines) == 4
