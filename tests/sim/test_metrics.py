"""The paper's metrics and failure categories on hand-made episode records; the report's
tables, files and charts from them."""

import csv
import json

import pytest
from unimanip.sim import eval_report, metrics
from unimanip.sim.metrics import (
    GRASP_COLLISION,
    GRASP_FAILURE,
    GROUNDING_ERROR,
    MOTION_ERROR,
    OTHER,
    PLACEMENT_ERROR,
)

GRASP = "move_to(node='orange_1', grasp=True)"
RELEASE = "move_to(node='plate_1', release=True, relation='in')"


def act(op, ok=True, failure="", moved=True):
    return {"node": "act", "op": op, "result": {"ok": ok, "failure": failure, "moved": moved}}


def verify(op, ok=True, checks=None):
    return {"node": "verify", "op": op,
            "verdict": {"success": ok, "checks": checks or {"tool succeeded": ok}}}


def rec(task="t1", success=True, target=True, distractors=(), in_container=(), trace=None,
        has_distractors=True, status=None, message="", reflections=0, suite="vla", variant="V3",
        agent="unimanip", **kw):
    if trace is None:
        trace = [act(GRASP), verify(GRASP), act(RELEASE), verify(RELEASE)]
    return {"key": f"{task}/{len(kw)}", "suite": suite, "task": task, "title": task.upper(),
            "task_format": "Put U in S", "has_distractors": has_distractors, "seed": 0,
            "variant": variant, "agent": agent, "success": success,
            "status": status or ("succeeded" if success else "failed"), "message": message,
            "judge": {"success": success, "target_grasped": target,
                      "distractors_grasped": list(distractors),
                      "distractors_in_container": list(in_container), "reason": "ok"},
            "trace": trace, "reflections": [{"diagnosis": "x"}] * reflections,
            "wall_time_s": 5.0, **kw}


# -- per-task metrics -------------------------------------------------------------------


def test_psr_dist_sr_per_task_and_macro_averages():
    rs = [rec("a", success=True), rec("a", success=False, target=True),
          rec("a", success=False, target=False, distractors=["apple"]),
          rec("a", success=True, distractors=["apple"]),
          rec("b", success=True, has_distractors=False), rec("b", success=False, target=False,
                                                             has_distractors=False)]
    tasks = metrics.task_metrics(rs)
    assert list(tasks) == ["a", "b"]
    a, b = tasks["a"], tasks["b"]
    assert (a["episodes"], a["psr"], a["dist"], a["sr"]) == (4, 0.75, 0.5, 0.5)
    assert (b["episodes"], b["psr"], b["dist"], b["sr"]) == (2, 0.5, None, 0.5)
    run = metrics.summarize_run(rs, "vla")
    assert run["episodes"] == 6
    assert run["sr"] == pytest.approx(0.5)
    assert run["psr"] == pytest.approx((0.75 + 0.5) / 2)   # macro: mean of task rates
    assert run["dist"] == pytest.approx(0.5)               # only the task with distractors
    assert "tsr" not in run


def test_paper_averages_are_macro_over_tasks_and_dist_over_distractor_tasks():
    # Table I, UniManip: PSR 95.63, Dist. 7.78 (nine distractor tasks), SR 93.75.
    rows = list(eval_report.PAPER["vla"].values())
    records = []
    for i, (psr, dist, sr) in enumerate(rows):
        for trial in range(10):
            records.append(rec(f"task{i:02d}", success=trial < sr // 10, target=trial < psr // 10,
                               distractors=["d"] if dist is not None and trial < dist // 10 else (),
                               has_distractors=dist is not None))
    run = metrics.summarize_run(records, "vla")
    assert run["psr"] == pytest.approx(0.95625)
    assert run["dist"] == pytest.approx(0.0778, abs=1e-4)
    assert run["sr"] == pytest.approx(0.9375)


def test_clutter_reports_tsr_and_long_horizon_sr_only():
    rs = [rec("c1", success=True, suite="clutter"), rec("c1", success=False, suite="clutter")]
    run = metrics.summarize_run(rs, "clutter")
    assert run["tsr"] == run["sr"] == 0.5 and "psr" not in run and "dist" not in run
    lh = metrics.summarize_run([rec("l1", suite="long-horizon")], "long-horizon")
    assert lh["sr"] == 1.0 and not {"psr", "dist", "tsr"} & set(lh)


def test_summarize_groups_by_suite_variant_agent():
    rs = [rec("a", variant="V1"), rec("a", variant="V3", success=False, target=False),
          rec("a", variant=None, agent="oracle"), rec("a", variant="V1")]
    runs = metrics.summarize(rs)
    assert [(r["suite"], r["variant"], r["agent"], r["episodes"]) for r in runs] == \
        [("vla", "V1", "unimanip", 2), ("vla", "V3", "unimanip", 1), ("vla", None, "oracle", 1)]
    assert runs[1]["sr"] == 0.0 and runs[1]["failure_breakdown"][GRASP_FAILURE] == 1.0


# -- failure categories -----------------------------------------------------------------


@pytest.mark.parametrize("trace, expected", [
    ([act(GRASP, False, "missed_grasp"), verify(GRASP, False)], GRASP_FAILURE),
    ([act(GRASP), verify(GRASP), act(RELEASE, False, "grasp_slip")], GRASP_FAILURE),
    ([act(GRASP), verify(GRASP, False, {"tool succeeded": True, "holding orange_1": False})],
     GRASP_FAILURE),
    ([act(GRASP, False, "collision")], GRASP_COLLISION),
    ([act(GRASP, False, "blocked")], GRASP_COLLISION),
    ([act(GRASP), verify(GRASP), act(RELEASE, False, "collision")], MOTION_ERROR),
    ([act(GRASP, False, "unreachable")], MOTION_ERROR),
    ([act(GRASP, False, "no_path")], MOTION_ERROR),
    ([act("operate(frame='drawer', t=[0.1, 0, 0])", False, "limit")], MOTION_ERROR),
    ([act(GRASP), verify(GRASP), act(RELEASE),
      verify(RELEASE, False, {"tool succeeded": True, "orange_1 in plate_1": False})],
     PLACEMENT_ERROR),
    ([act(GRASP, False, "not_found")], GROUNDING_ERROR),
])
def test_failure_category_from_the_trace(trace, expected):
    r = rec(success=False, target=True, trace=trace)
    assert metrics.assign_failure_category(r) == expected


def test_success_has_no_category_but_may_have_a_first_failure():
    r = rec(success=True, trace=[act(GRASP), verify(GRASP), act(RELEASE, False, "grasp_slip"),
                                 {"node": "reflect", "diagnosis": "grasp_slip", "action": "repair"},
                                 act(GRASP), verify(GRASP), act(RELEASE), verify(RELEASE)],
            reflections=1)
    assert metrics.assign_failure_category(r) is None
    assert metrics.first_failure_category(r) == GRASP_FAILURE
    assert metrics.first_failure_category(rec(success=True)) is None


def test_last_cause_wins_after_a_repair_and_consequences_are_skipped():
    # V3: slip repaired, then the regrasp collides and the agent gives up.
    r = rec(success=False, trace=[act(GRASP), verify(GRASP), act(RELEASE, False, "grasp_slip"),
                                  act(GRASP, False, "collision")])
    assert metrics.assign_failure_category(r) == GRASP_COLLISION
    assert metrics.first_failure_category(r) == GRASP_FAILURE
    # Open loop: a missed grasp, then the release fails because nothing is held.
    r = rec(success=False, target=False,
            trace=[act(GRASP, False, "missed_grasp"), verify(GRASP),
                   act(RELEASE, False, "not_holding", moved=False), verify(RELEASE, False)])
    assert metrics.assign_failure_category(r) == GRASP_FAILURE


def test_grounding_from_the_judge_overrides_the_trace():
    # The agent grasped and placed a distractor: its own trace is all success.
    r = rec(success=False, target=False, distractors=["apple"], in_container=["apple"])
    assert metrics.assign_failure_category(r) == GROUNDING_ERROR
    r = rec(success=False, target=False, distractors=["apple"],
            trace=[act(GRASP), verify(GRASP), act(RELEASE, False, "collision")])
    assert metrics.assign_failure_category(r) == GROUNDING_ERROR
    # A distractor touched while the target was handled is not a grounding error.
    r = rec(success=False, target=True, distractors=["apple"],
            trace=[act(GRASP), verify(GRASP), act(RELEASE, False, "unreachable")])
    assert metrics.assign_failure_category(r) == MOTION_ERROR


def test_grounding_refusals_are_grounding_errors_other_refusals_are_not():
    unseen = rec(success=False, target=False, status="refused",
                 message="nothing matches 'the purple plate'",
                 trace=[{"node": "plan", "ok": False, "refusal": "nothing matches 'the purple "
                         "plate'", "missing": ["the purple plate"]}])
    assert metrics.assign_failure_category(unseen) == GROUNDING_ERROR
    ambiguous = rec(success=False, target=False, status="refused", trace=[],
                    message="'the plate' is ambiguous: plate_1, plate_2")
    assert metrics.assign_failure_category(ambiguous) == GROUNDING_ERROR
    unreadable = rec(success=False, target=False, status="refused", trace=[],
                     message="cannot read 'open the drawer': the rule brain understands put ...")
    assert metrics.assign_failure_category(unreadable) == OTHER
    assert metrics.assign_failure_category(
        rec(success=False, target=False, message="no valid plan: bad json", trace=[])) == OTHER


def test_judge_fallback_when_the_agent_believed_it_succeeded():
    assert metrics.assign_failure_category(rec(success=False, target=False)) == GRASP_FAILURE
    assert metrics.assign_failure_category(rec(success=False, target=True)) == PLACEMENT_ERROR
    crashed = {"task": "a", "success": False, "judge": {}, "trace": [], "status": "crashed"}
    assert metrics.assign_failure_category(crashed) == OTHER


def test_breakdown_is_a_fraction_of_all_episodes():
    rs = [rec(), rec(), rec(success=False, target=False),
          rec(success=False, trace=[act(GRASP, False, "unreachable")])]
    b = metrics.breakdown(rs)
    assert set(b) == set(metrics.ALL_CATEGORIES)
    assert b[GRASP_FAILURE] == 0.25 and b[MOTION_ERROR] == 0.25
    assert sum(b.values()) == pytest.approx(0.5)


# -- the report -------------------------------------------------------------------------


def _runs():
    rs = [rec("vla12_put_orange_in_yellow_plate", success=True),
          rec("vla12_put_orange_in_yellow_plate", success=False, target=False),
          rec("vla01_put_carrot_in_yellow_plate", has_distractors=False),
          rec("clutter03_put_tomato_in_basket", suite="clutter", success=False,
              trace=[act(GRASP, False, "collision")]),
          rec("lh1", suite="long-horizon", variant="V1", success=False),
          rec("lh1", suite="long-horizon", variant="V3")]
    return rs, eval_report.attach_paper(metrics.summarize(rs))


def test_tables_put_the_papers_figures_beside_ours():
    _, runs = _runs()
    tables = eval_report.suite_tables(runs)
    titles = [t.title for t in tables]
    assert titles[0].startswith("Runs")
    assert tables[0].rows[0][:4] == ["vla", "unimanip", "V3", "3"]
    assert any(t.startswith("Table I") for t in titles)
    assert any(t.startswith("Table III") for t in titles)
    assert any(t.startswith("Table VI") for t in titles)
    assert titles[-1].startswith("Failure breakdown")
    t1 = next(t for t in tables if t.title.startswith("Table I:"))
    row = next(r for r in t1.rows if r[1] == "VLA12_PUT_ORANGE_IN_YELLOW_PLATE")
    assert row[3:6] == ["50.0", "0.0", "50.0"] and row[6:9] == ["100", "10", "100"]
    assert t1.average_row[6:] == ["95.63", "7.78", "93.75"]
    carrot = next(r for r in t1.rows if r[1].startswith("VLA01"))
    assert carrot[4] == "--" and carrot[7] == "--"
    t3 = next(t for t in tables if t.title.startswith("Table III"))
    assert t3.rows[0][2:] == ["0.0", "90"] and t3.average_row[-1] == "82.5"
    fails = tables[-1]
    clutter = fails.rows[2]  # vla (final, first), then clutter (final, first)
    assert clutter[:4] == ["clutter unimanip V3", "final", "1", "0.0"]
    assert clutter[fails.columns.index("Grasp collision")] == "100.0"
    assert fails.average_row[0] == eval_report.PAPER_LABEL
    assert fails.average_row[fails.columns.index("Grasp failure")] == "16.3"
    text = eval_report.tables_text(tables)
    assert eval_report.PAPER_LABEL in text and "Grasp collision" in text
    vla_run = runs[0]
    assert vla_run["per_task"][0]["paper_real_robot"] == {"psr": 1.0, "dist": 0.1, "sr": 1.0}


def test_results_files_and_charts(tmp_path):
    records, runs = _runs()
    files = eval_report.write_results(tmp_path, {"runs": runs, "wall_time_s": 1.0}, records)
    data = json.loads(files["results.json"].read_text())
    assert len(data["episodes"]) == len(records) and data["runs"][0]["suite"] == "vla"
    rows = list(csv.DictReader(files["results.csv"].open()))
    assert len(rows) == len(records)
    assert {"task", "seed", "variant", "success", "partial_success", "distractor_grasped",
            "failure_category", "reflections", "wall_time_s"} <= set(rows[0])
    assert rows[1]["failure_category"] == GRASP_FAILURE and rows[1]["success"] == "0"
    charts = eval_report.write_charts(tmp_path, runs)
    assert {"vla.png", "clutter.png", "variants.png", "failure_breakdown.png"} <= set(charts)
    for p in charts.values():
        assert p.exists() and p.stat().st_size > 1000
