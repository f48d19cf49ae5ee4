"""simcore.studies.local: a study run on this machine, its failed points kept with
their reason, its outputs; with real turnout passes on two processes the shared
contact tables are built once."""

from __future__ import annotations

import json

import pytest

from simcore.studies.definition import StudyDefinition
from simcore.studies.local import run_study


@pytest.fixture
def fake_kind(monkeypatch):
    import simcore.analyses as analyses

    monkeypatch.setitem(analyses._REGISTRY, "test_study_point", "tests.e2e.study_kinds:POINT")


def test_a_failed_point_is_kept_with_its_reason_and_the_others_count(tmp_path, fake_kind):
    study = StudyDefinition.model_validate({
        "name": "three", "kind": "test_study_point",
        "base": {"value": 1.0, "fail_above": 2.5, "steps": 1, "step_seconds": 0.0},
        "axes": [{"path": "value", "values": [1.0, 2.0, 3.0]}]})
    seen = []
    run = run_study(study, tmp_path / "out", workers=1, on_point=lambda i, o: seen.append(i))
    assert sorted(seen) == [0, 1, 2]
    assert run.status == "completed_with_failures"
    assert run.counts == {"succeeded": 2, "failed": 1}
    failed = run.points[2]
    assert failed["values"] == {"value": 3.0}
    assert failed["error"].startswith("DerailmentError: derailment indicated at s = 42.00 m")
    out = tmp_path / "out"
    record = json.loads((out / "study.json").read_text())
    assert record["status"] == "completed_with_failures" and len(record["points"]) == 3
    assert (out / "points" / "002" / "error.txt").read_text().startswith("DerailmentError")
    assert json.loads((out / "points" / "000" / "summary.json").read_text())["value"] == 1.0
    table = json.loads((out / "table.json").read_text())
    assert [r["status"] for r in table["rows"]] == ["succeeded", "succeeded", "failed"]
    assert (out / "table.csv").read_text().splitlines()[0].startswith("point,job_id,status")
    assert (out / "figures" / "by_value.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_two_processes_share_one_table_build(tmp_path):
    base = {"turnout": {"catalogue": "vampire_1_9_r190", "route": "diverging"},
            "vehicle": {"catalogue": "container_wagon_92t"}, "speed_kmh": 40,
            "run_from": 25, "run_to": 40,
            "numerics": {"table_points": 41, "section_spacing": 5.0},
            "output": {"figures": False, "distributions": False, "sample_spacing": 0.1}}
    study = StudyDefinition.model_validate({
        "name": "speeds", "kind": "turnout_pass", "base": base,
        "axes": [{"path": "speed_kmh", "values": [40, 50, 60], "unit": "km/h"}]})
    cache = tmp_path / "cache"
    run = run_study(study, tmp_path / "out", workers=2, cache_dir=cache)
    assert run.status == "succeeded", run.points
    cached = []
    for p in run.points:
        s = json.loads((tmp_path / "out" / "points" / f"{p['index']:03d}" / "summary.json")
                       .read_text())
        cached += [t["cached"] for t in s["run"]["contact_tables"]]
    assert cached.count(False) == 1, cached
    assert len(list(cache.glob("contact-tables-*.npz"))) == 1
    table = json.loads((tmp_path / "out" / "table.json").read_text())
    speeds = {r["speed_kmh"] for r in table["rows"] if r["panel"] == "switch"}
    assert speeds == {40, 50, 60}
    # the switch panel's largest wear number is the run's when the run's lies in it
    for r in table["rows"]:
        if r["panel"] != "run" or r["s_T_gamma_max_m"] is None:
            continue
        if 30.87 <= r["s_T_gamma_max_m"] < 37.28:
            (sw,) = [q for q in table["rows"] if q["panel"] == "switch" and all(
                q[k] == r[k] for k in ("point", "wheelset", "wheel", "zone"))]
            assert sw["T_gamma_max_N"] == pytest.approx(r["T_gamma_max_N"], rel=1e-6)
    # the comparison figures are drawn by the pool's processes: the same PNGs as
    # drawn in this process from the stored points
    from simcore.studies.local import draw_figures

    again = tmp_path / "again"
    again.mkdir()
    (again / "points").symlink_to(tmp_path / "out" / "points")
    names = draw_figures(study, again, run.points, None)
    assert sorted(names) == run.figures and names
    for name in names:
        assert ((tmp_path / "out" / "figures" / f"{name}.png").read_bytes()
                == (again / "figures" / f"{name}.png").read_bytes())
