"""The findings docs/results.md opens with (uavmarl.evaluation.findings): each number is the one the
full views print, and the map's verdict applies the science's aim (+20, the paired interval above 0)."""
from __future__ import annotations

from repo import REPO, remember

from uavmarl.evaluation import budget, doc_figures, findings, observability
from uavmarl.evaluation.observability import Difference

RESULTS = REPO / "results"


def test_the_field_line_quotes_the_budget_views_difference_to_the_closest_algorithm():
    runs = budget.runs_table(doc_figures.folders(RESULTS, doc_figures.BUDGET))
    rows = [r for r in budget.differences(runs) if "(BenchMARL)" in r]
    diffs = {r.split(" | ")[0].strip("| "): r.split(" | ")[2] for r in rows}  # label -> "+81 ± 45"
    closest = min(diffs, key=lambda k: int(diffs[k].split()[0]))
    assert f"the closest {closest} at {diffs[closest]}" in findings.field(RESULTS)


def test_the_map_line_takes_the_best_method_per_radius_and_applies_the_aim(monkeypatch):
    def fake(df):
        return [(1400.0, "proposed_heard", "ctde_dnn", Difference(25.0, 10.0, 12.0, 5)),
                (1400.0, "comp2_heard", "ctde_dnn", Difference(-5.0, 3.0, 3.0, 5)),
                (2100.0, "broadcast_heard", "ctde_dnn", Difference(30.0, 40.0, 41.0, 5))]  # interval not above 0

    monkeypatch.setattr(observability, "against_best", fake)
    monkeypatch.setattr(findings.tables, "load", lambda *folders: None)
    remember(*((m, "pomdp") for m in ("proposed_heard", "comp2_heard", "broadcast_heard", "ctde_dnn")))
    line = findings.map_verdict(RESULTS)
    assert "1,400 m: Proposed (A: heard) − CTDE-DNN +25 ± 10; 2,100 m: Broadcast (A: heard) − CTDE-DNN +30 ± 40" in line
    quick, paper = line.split(" At the paper's scale ")
    assert quick.endswith("is met at 1,400 m.")  # the paper's folders get the same fake: the same verdict
    assert paper == ("(50,000 episodes, 5 seeds), 1,400 m: Proposed (A: heard) − CTDE-DNN +25 ± 10; "
                     "2,100 m: Broadcast (A: heard) − CTDE-DNN +30 ± 40: the aim is met at 1,400 m.")


def test_the_map_line_of_today_names_each_radius_run():
    line = findings.map_verdict(RESULTS)
    radii = sorted({observability.radius_text(r) for r, *_ in observability.against_best(
        findings.tables.load(*doc_figures.folders(RESULTS, findings.MAP)))})
    assert all(f"{r}: " in line for r in radii) and len(radii) >= 2
