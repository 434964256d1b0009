"""The envelope's store keeps its word: torn rows cut and re-run, exact case ids, the archive's hash, one-line
refusals (exit 2) for bad folders and options -- without running a case (issue 15)."""

from __future__ import annotations

import json

import pytest

from cargo_cosim.cli import main
from cargo_cosim.errors import OptionError
from cargo_cosim.sweep.cases import make_cases, parse_speeds_kmh
from cargo_cosim.sweep.store import CaseStore, content_hash
from cargo_cosim.sweep.worker import CASE_FIELDS

OPTIONS = {"settings": {"stop_time_s": 1.0}, "cases": ["v40_E_s1", "v60_E_s1"], "system_sha256": "ab" * 32}


def _row(case_id, status="ok"):
    row = {k: "1" for k in CASE_FIELDS}
    row.update(case_id=case_id, status=status, error="" if status == "ok" else "it, broke \"badly\"")
    return row


def test_a_torn_last_row_is_cut_and_its_case_runs_again(tmp_path):
    store = CaseStore(tmp_path, OPTIONS)
    store.append(_row("v40_E_s1"))
    store.append(_row("v60_E_s1"))
    data = (tmp_path / "cases.csv").read_bytes()
    (tmp_path / "cases.csv").write_bytes(data[:-7])  # a crash in the middle of the last append
    again = CaseStore(tmp_path, OPTIONS)
    assert again.done_ids() == {"v40_E_s1"}
    assert (tmp_path / "cases.csv").read_bytes() == data[: data.rindex(b"v60_E_s1")]  # cut after the last whole row
    again.append(_row("v60_E_s1"))
    assert [r["case_id"] for r in again.rows()] == ["v40_E_s1", "v60_E_s1"]


def test_failed_cases_are_not_done_unless_kept_and_a_retry_replaces_their_row(tmp_path):
    store = CaseStore(tmp_path, OPTIONS)
    store.append(_row("v40_E_s1", "failed"))
    assert store.done_ids() == set() and store.done_ids(retry_failed=False) == {"v40_E_s1"}
    store.append(_row("v40_E_s1"))
    store.rewrite_sorted(OPTIONS["cases"])
    rows = store.rows()
    assert len(rows) == 1 and rows[0]["status"] == "ok"
    assert (tmp_path / "cases.csv").read_text().count("v40_E_s1") == 1


def test_a_changed_archive_or_options_is_refused_unless_restarted(tmp_path):
    CaseStore(tmp_path, OPTIONS).append(_row("v40_E_s1"))
    changed = dict(OPTIONS, system_sha256="cd" * 32)
    with pytest.raises(OptionError, match="another archive"):
        CaseStore(tmp_path, changed)
    with pytest.raises(OptionError, match=r"other options \(settings differ\)"):
        CaseStore(tmp_path, dict(OPTIONS, settings={"stop_time_s": 2.0}))
    fresh = CaseStore(tmp_path, changed, restart=True)
    assert fresh.rows() == [] and (tmp_path / "cases.csv.old").exists()
    assert json.loads((tmp_path / "sweep.json").read_text()) == changed


def test_a_corrupt_sweep_json_or_a_file_as_out_is_one_line(tmp_path):
    (tmp_path / "sweep.json").write_text('{"settings": ')
    with pytest.raises(OptionError, match="not a readable sweep description") as err:
        CaseStore(tmp_path, OPTIONS)
    assert "\n" not in str(err.value)
    assert CaseStore(tmp_path, OPTIONS, restart=True).rows() == []
    a_file = tmp_path / "f"
    a_file.write_text("x")
    with pytest.raises(OptionError, match="is a file"):
        CaseStore(a_file, OPTIONS)


def test_case_ids_are_exact_and_collisions_refused():
    a, b = make_cases([60.0, 60.0000001], ["E"], 1)
    assert (a.case_id, b.case_id) == ("v60_E_s1", "v60.0000001_E_s1")
    with pytest.raises(OptionError, match="same case"):
        make_cases([60.0, 60.0], ["E"], 1)
    with pytest.raises(OptionError, match="seeds must lie"):
        make_cases([60.0], ["E"], 2, base_seed=2 ** 31 - 1)
    for bad in ("nan", "inf", "60,nan"):
        with pytest.raises(OptionError, match="finite"):
            parse_speeds_kmh(bad)


def test_content_hash_follows_the_bytes(tmp_path):
    f = tmp_path / "s.ssp"
    f.write_bytes(b"one")
    first = content_hash(f)
    f.write_bytes(b"two")
    assert content_hash(f) != first and len(first) == 64


@pytest.mark.parametrize("extra, needle", [
    (["--parameter-set", "no-such-set"], "no-such-set"),
    (["--stop-time", "nan"], "--stop-time"),
    (["--step-size", "-1"], "--step-size"),
    (["--base-seed", "-3"], "seeds must lie"),
    (["--set", "cargo.no_such=1"], "no_such"),
], ids=["parameter-set", "stop-time nan", "step-size", "seed", "set"])
def test_bad_options_are_refused_before_the_first_case(system_ssp, tmp_path, capsys, extra, needle):
    out = tmp_path / "o"
    code = main(["envelope", str(system_ssp), "--speeds", "60", "--classes", "E", "--seeds", "1", "--quiet",
                 "--out", str(out)] + extra)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and needle in err[0], err
    assert not (out / "cases.csv").exists()
