"""Unit tests of the sweep's pure parts: case parsing, metrics from recorded columns, aggregation, the store."""

import numpy as np
import pytest

from cargo_cosim.errors import OptionError, UserInputError
from cargo_cosim.sweep.aggregate import envelope_rows, safe_speed_per_class
from cargo_cosim.sweep.cases import Case, make_cases, parse_road_classes, parse_speeds_kmh
from cargo_cosim.sweep.metrics import case_metrics, rising_edges, true_duration_s
from cargo_cosim.sweep.store import CaseStore


@pytest.mark.parametrize(
    "text, expected",
    [("40,60,80", [40.0, 60.0, 80.0]), ("30:90:30", [30.0, 60.0, 90.0]), ("50:60:20", [50.0]), ("72.5", [72.5])],
    ids=["list", "range-inclusive", "range-short", "single"],
)
def test_parse_speeds(text, expected):
    assert parse_speeds_kmh(text) == pytest.approx(expected)


@pytest.mark.parametrize("text", ["", "a,b", "60:30:10", "0,50", "1:2", "10:20:0"])
def test_parse_speeds_rejects(text):
    with pytest.raises(OptionError, match="--speeds"):
        parse_speeds_kmh(text)


@pytest.mark.parametrize(
    "text, expected",
    [("A-H", list("ABCDEFGH")), ("C,E", ["C", "E"]), ("b-d,g", ["B", "C", "D", "G"]), ("E,C-E", ["E", "C", "D"])],
)
def test_parse_classes(text, expected):
    assert parse_road_classes(text) == expected


@pytest.mark.parametrize("text", ["I", "H-A", "A-", "AB"])
def test_parse_classes_rejects(text):
    with pytest.raises(OptionError, match="--classes"):
        parse_road_classes(text)


def test_case_overrides_and_ids():
    case = Case(72.0, "E", 3)
    assert case.case_id == "v72_E_s3"
    assert case.road_class_index == 5
    assert case.overrides() == ("road.speed=20.0", "road.road_class=5", "road.seed=3")
    assert case.overrides("r")[0] == "r.speed=20.0"
    cases = make_cases([40, 60], ["A", "E"], seeds=2)
    assert len(cases) == 8 and len({c.case_id for c in cases}) == 8


def test_flag_helpers():
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    flag = np.array([0, 1, 1, 0, 1])
    # true during [0.1, 0.3): 0.2 s; the last sample holds for no time
    assert true_duration_s(t, flag) == pytest.approx(0.2)
    assert rising_edges(flag) == 2
    assert rising_edges(np.array([1, 1, 0])) == 1


def test_case_metrics_from_columns():
    t = np.linspace(0.0, 1.0, 11)
    names = ["vehicle.z_platform", "vehicle.a_platform", "cargo.z_cargo", "cargo.utilization", "cargo.slack",
             "cargo.overload"]
    values = np.zeros((11, len(names)))
    values[:, 0] = 0.01 * t
    values[:, 1] = -3.0 * t
    values[:, 2] = 0.03 * t
    values[:, 3] = 0.5 + 0.2 * t
    values[5:7, 4] = 1
    values[8, 5] = 1
    m = case_metrics(t, names, values)
    assert m.max_utilization == pytest.approx(0.7)
    assert m.slack_time_s == pytest.approx(0.2)
    assert m.overload_events == 1
    assert m.max_cargo_platform_displacement_m == pytest.approx(0.02)
    assert m.max_platform_acceleration_m_per_s2 == pytest.approx(3.0)
    assert m.sliding is None
    with pytest.raises(UserInputError, match="utilization"):
        case_metrics(t, names[:3], values[:, :3])


def _row(speed, cls, seed, util, status="ok", slack=0.0, overload=0):
    return {"case_id": f"v{speed}_{cls}_s{seed}", "speed_kmh": str(speed), "road_class": cls, "seed": str(seed),
            "status": status, "max_utilization": "" if status != "ok" else str(util), "slack_time_s": str(slack),
            "overload_events": str(overload), "max_cargo_platform_displacement_m": "0.01",
            "max_platform_acceleration_m_per_s2": "1.0", "sliding": "", "tipping": ""}


def test_envelope_aggregation_and_safe_speed():
    rows = [_row(40, "E", s, u) for s, u in enumerate([0.5, 0.7, 0.9])]
    rows += [_row(80, "E", s, u) for s, u in enumerate([0.8, 1.2, 0.9])]
    rows += [_row(40, "H", 0, 0.3, slack=0.5), _row(80, "H", 0, 0.0, status="failed")]
    env = {(r["speed_kmh"], r["road_class"]): r for r in envelope_rows(rows)}
    cell = env[(40.0, "E")]
    assert cell["utilization_p95"] == pytest.approx(np.percentile([0.5, 0.7, 0.9], 95))
    assert cell["utilization_mean"] == pytest.approx(0.7) and cell["safe"] == 1
    assert env[(80.0, "E")]["safe"] == 0  # P95 of (0.8, 1.2, 0.9) = 1.17 > 1
    assert env[(40.0, "H")]["safe"] == 0  # slack
    assert env[(80.0, "H")]["seeds_failed"] == 1 and env[(80.0, "H")]["safe"] == 0
    speeds = safe_speed_per_class(list(env.values()))
    assert speeds["E"]["highest_safe_speed_kmh"] == 40.0
    assert speeds["H"]["highest_safe_speed_kmh"] is None


def test_store_resume_and_refuses_other_options(tmp_path):
    store = CaseStore(tmp_path, {"a": 1})
    store.append(_row(40, "E", 1, 0.5))
    store.append(_row(20, "E", 1, 0.4))
    assert CaseStore(tmp_path, {"a": 1}).done_ids() == {"v40_E_s1", "v20_E_s1"}
    store.rewrite_sorted(["v20_E_s1", "v40_E_s1"])
    assert [r["case_id"] for r in store.rows()] == ["v20_E_s1", "v40_E_s1"]
    with pytest.raises(OptionError, match="other options"):
        CaseStore(tmp_path, {"a": 2})
