"""The sweep report: learning-curve figures, per-10 % binning and seed statistics against hand
computations, the report's sections and links on a tiny trained sweep, and bad run directories
(missing config.yaml, truncated metrics.csv, corrupt checkpoint, empty or missing sweep).

The tiny sweep is 2 methods x 2 seeds of 8 episodes (2 iterations of 4 worlds) on a 3-agent
world of 8 steps, evaluated in 2 episodes; the curve tests use hand-written run directories.
"""
from __future__ import annotations

import math
import re
import statistics
import struct
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from omegaconf import OmegaConf
from repo import REPO, recorded, remember

from uavmarl.evaluation import aggregates, claims, curves, paper, report, tables
from uavmarl.evaluation.runs import Run, load_run, scan_runs
from uavmarl.evaluation.stats import mean_ci95

TINY = [
    "num_envs=4", "trainer.episodes=8", "trainer.updates_per_batch=1", "trainer.batch_size=16",
    "trainer.buffer_size=1000", "trainer.warmup_episodes=4", "trainer.eval_every=1", "trainer.eval_envs=2",
    "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1",
    "env.n_ues=5", "env.n_agents=3", "env.n_nonagents=1", "env.episode_steps=8",
    "env.name=pomdp_tiny",  # a world named by hand keeps its name (docs/model.md section 2.11)
]
QUANTITIES = ("return", "support_rate", "qos_total", "overlap")


def png_size(path: Path) -> tuple[int, int]:
    head = Path(path).read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def px(figsize) -> tuple[int, int]:
    return round(figsize[0] * curves.DPI), round(figsize[1] * curves.DPI)


ALGORITHM_OF = {"proposed": "ctde_sac", "comp1": "iql", "comp2": "ctde_sac", "random": "random", "spread": "spread",
                "planner": "planner", "proposed_own": "ctde_sac", "proposed_shared": "ctde_sac", "comp2_own": "ctde_sac",
                "ctde_dnn": "ctde_sac", "comp1_individual": "iql", "comp1_double": "iql", "comp1_dueling": "iql",
                "proposed_tuned": "ctde_sac", "comp1_tuned": "iql", "comp2_tuned": "ctde_sac",
                "formation": "spread"}


def fake_run(root: Path, env: str, method: str, seed: int, *, episodes: int = 40, steps=(8, 16, 24, 32, 40),
             n_agents: int = 3, skip: tuple[str, ...] = (), scale: float = 1.0) -> Path:
    """A hand-written run directory: config.yaml and metrics.csv with train/ and eval/ metrics
    (eval also at step 0); values are simple functions of step and seed."""
    d = root / f"{env}_{method}_{seed}"
    d.mkdir(parents=True)
    cfg = OmegaConf.merge(recorded(method, env), {"seed": seed, "method": {"algorithm": ALGORITHM_OF[method]},
                                                  "trainer": {"episodes": episodes}})
    (d / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    names = [*QUANTITIES, *(f"return_agent{m}" for m in range(n_agents))]
    lines = ["step,name,value"]
    for src, ss in (("eval", (0, *steps)), ("train", steps)):
        for s in ss:
            for n in names:
                if f"{src}/{n}" not in skip and n not in skip:
                    lines.append(f"{s},{src}/{n},{scale * (s + seed + len(n)) / 10:.6g}")
    (d / "metrics.csv").write_text("\n".join(lines) + "\n")
    return d


# two-sided 95 % Student-t quantiles in closed form: 1 degree of freedom tan(0.475 pi), 2: 0.95 / sqrt(2 * 0.975 * 0.025)
T95_1 = math.tan(0.475 * math.pi)  # 12.706
T95_2 = 0.95 / math.sqrt(2 * 0.975 * 0.025)  # 4.303


def run_of(series: dict[str, dict[int, float]], episodes: int = 100, seed: int = 0) -> Run:
    return Run(Path(f"/x/{seed}"), "proposed", "pomdp", seed, series, episodes)


# ---------------------------------------------------------------- statistics by hand


def test_bin_tenths_against_hand_computation():
    # 100 episodes: slice k holds steps in (10k, 10k+10]; step 0 joins the first, steps past the end the last
    r = run_of({"train/x": {0: 1.0, 5: 2.0, 10: 6.0, 15: 4.0, 20: 8.0, 55: 3.0, 100: 5.0, 120: 7.0}})
    b = curves.bin_tenths(r, "train/x")
    assert b[0] == pytest.approx((1 + 2 + 6) / 3)
    assert b[1] == pytest.approx((4 + 8) / 2)
    assert b[5] == pytest.approx(3.0)
    assert b[9] == pytest.approx((5 + 7) / 2)
    assert all(math.isnan(b[k]) for k in (2, 3, 4, 6, 7, 8))
    # explicit total, and a run that does not know its length uses its last step
    assert curves.bin_tenths(r, "train/x", total=200)[0] == pytest.approx((1 + 2 + 6 + 4 + 8) / 5)
    r0 = Run(Path("/x"), "proposed", "pomdp", 0, {"train/x": {i: float(i) for i in range(1, 21)}}, 0)
    assert curves.bin_tenths(r0, "train/x") == pytest.approx([1.5 + 2 * k for k in range(10)])
    assert curves.slice_index(10, 100) == 0 and curves.slice_index(11, 100) == 1 and curves.slice_index(0, 100) == 0
    assert all(math.isnan(v) for v in curves.bin_tenths(r, "train/missing"))


def test_binned_curve_mean_and_ci_over_seeds():
    runs = [run_of({"train/x": {10 * (k + 1): v + k for k in range(10)}}, seed=i) for i, v in enumerate((1.0, 2.0, 6.0))]
    mean, ci, n = curves.binned_curve(runs, "train/x")
    assert n == 3
    # seeds give 1+k, 2+k, 6+k: mean 3+k, sd sqrt(((-2)^2+(-1)^2+3^2)/2) = sqrt(7), t(2) = 4.303
    assert mean == pytest.approx([3.0 + k for k in range(10)])
    assert ci == pytest.approx([T95_2 * math.sqrt(7) / math.sqrt(3)] * 10)


def test_seed_curve_mean_ci_and_alignment():
    a = run_of({"eval/x": {0: 1.0, 4: 2.0, 8: 3.0, 12: 4.0}}, seed=0)
    b = run_of({"eval/x": {0: 3.0, 4: 4.0, 8: 5.0}}, seed=1)  # a shorter run
    c = run_of({"eval/y": {0: 1.0}}, seed=2)  # without the metric: left out
    curve = curves.seed_curve([a, b, c], "eval/x")
    assert curve.steps == [0, 4, 8] and curve.n == 2
    assert curve.mean == pytest.approx([2.0, 3.0, 4.0])
    # two values 2 apart: sd sqrt(2), t(1) = 12.706, CI = 12.706 sqrt(2) / sqrt(2)
    assert curve.ci == pytest.approx([T95_1] * 3)
    assert "aligned on the 3 steps" in curve.note
    assert mean_ci95([1.0, 2.0, 3.0]) == pytest.approx((2.0, T95_2 / math.sqrt(3)))
    sixty_one = [float(i % 2) for i in range(61)]  # 60 degrees of freedom: t = 2.000298, not the normal 1.96
    assert mean_ci95(sixty_one)[1] == pytest.approx(2.000298 * statistics.stdev(sixty_one) / math.sqrt(61), rel=1e-5)
    # no common step: each step averages the seeds that logged it
    d = run_of({"eval/x": {2: 10.0}}, seed=3)
    e = run_of({"eval/x": {6: 20.0}}, seed=4)
    curve = curves.seed_curve([d, e], "eval/x")
    assert curve.steps == [2, 6] and curve.mean == [10.0, 20.0] and curve.ci == [0.0, 0.0] and "share no step" in curve.note
    assert curves.seed_curve([c], "eval/x") is None


# ---------------------------------------------------------------- figures


@pytest.mark.slow
def test_every_learning_curve_figure_written(tmp_path):
    root = tmp_path / "sweep"
    for env in curves.ENVS:
        for m in curves.METHODS:
            for s in (0, 1, 2):
                fake_run(root, env, m, s, scale=1 + s)
    fake_run(root, "pomdp", "proposed", 3, steps=(8, 16), episodes=40)  # a shorter run of a 4th seed
    runs, bad = scan_runs(root)
    assert len(runs) == 2 * len(curves.METHODS) * 3 + 1 and not bad
    notes: list[str] = []
    figs = {f"{env}/{kind}": path for env, kinds in curves.learning_curve_figures(runs, tmp_path / "figs", notes=notes).items()
            for kind, path in kinds.items()}
    expected = {}
    for env in curves.ENVS:
        for q in QUANTITIES:
            expected[f"{env}/{q}"] = px(curves.FIGSIZE)
            expected[f"{env}/binned_{q}"] = px(curves.BAR_FIGSIZE)
        for src in ("eval", "train"):
            expected[f"{env}/return_per_agent_{src}"] = px(curves.GRID_FIGSIZE)
    assert set(figs) == set(expected)
    for name, path in figs.items():
        assert path.is_file() and path.stat().st_size > 5000, name
        assert png_size(path) == expected[name], name
        assert path.parent == tmp_path / "figs"
    assert any("pomdp/proposed" in n and "aligned" in n for n in notes)  # the short seed was noted


@pytest.mark.slow
def test_missing_metrics_are_skipped_with_a_note(tmp_path):
    root = tmp_path / "sweep"
    fake_run(root, "pomdp", "proposed", 0, skip=("overlap",))
    fake_run(root, "pomdp", "comp1", 0, skip=("overlap", "eval/support_rate"))
    fake_run(root, "fomdp", "comp1", 0, n_agents=0)  # no per-agent returns at all
    empty = root / "empty_metrics"
    empty.mkdir()
    (empty / "config.yaml").write_text("seed: 0\nenv: {name: pomdp}\nmethod: {name: comp2}\n")
    (empty / "metrics.csv").write_text("step,name,value\n")
    runs, _ = scan_runs(root)
    notes: list[str] = []
    figs = curves.learning_curve_figures(runs, tmp_path / "figs", notes=notes)
    assert "overlap" not in figs["pomdp"] and "binned_overlap" not in figs["pomdp"]
    assert "support_rate" in figs["pomdp"]  # the train panel and Proposed's eval remain
    assert "return_per_agent_eval" not in figs["fomdp"] and "return" in figs["fomdp"]
    text = "\n".join(notes)
    assert "pomdp: no overlap logged by any run" in text
    assert "pomdp/comp1: no eval/support_rate" in text
    assert "fomdp: no per-agent return" in text
    assert "empty_metrics: no readable metrics" in text


def test_methods_without_learning_are_reference_lines(tmp_path):
    from matplotlib.figure import Figure

    root = tmp_path / "sweep"
    for m in ("proposed", "spread"):
        for s in (0, 1):
            fake_run(root, "pomdp", m, s)
    runs, _ = scan_runs(root)
    assert {r.method: r.learns for r in runs} == {"proposed": True, "spread": False}
    assert run_of({}).learns  # no method.algorithm in the config: treated as learning
    ax = Figure().subplots()
    assert curves.plot_lines(ax, curves.by_env_method(runs)["pomdp"], "eval/return", "pomdp", [])
    lines = {line.get_label(): line for line in ax.get_lines()}
    # spread: one level, the mean over both seeds and every logged step (0, 8, ..., 40) of (step + seed + 6) / 10
    level = statistics.fmean((step + seed + 6) / 10 for seed in (0, 1) for step in (0, 8, 16, 24, 32, 40))
    spread = lines[f"Spread (reference) (2 seeds), mean {level:.3g}"]
    assert list(spread.get_ydata()) == pytest.approx([level, level]) and spread.get_linestyle() == "--"
    proposed = lines["Proposed (2 seeds)"]
    assert list(proposed.get_xdata()) == [0, 8, 16, 24, 32, 40]  # a curve over training
    assert math.isnan(curves.reference_level(runs, "eval/missing"))


# ---------------------------------------------------------------- the report of a hand-written results folder


METHOD_RANK = {"random": 0, "spread": 1, "comp1": 2, "proposed": 3}  # returns: 1000 + 100 rank + seed ± 1
T = 40


def results_folder(root: Path, *, steps: bool = True) -> Path:
    """A results folder as ``collect`` writes it, with numbers set by hand: per run two test episodes
    of return ``1000 + 100 rank + seed - 1`` and ``+ 1``, agent ``m``'s return ``100 + m ∓ 1``, a battery of
    0.6 at the end and 0.8 on average (untrained: 0.2 and 0.64), and in ``steps.csv`` ``t / 5`` UEs served
    by the agents at state ``t`` (``t / 20`` each) and 1 by the non-agents."""
    for method, rank in METHOD_RANK.items():
        learns = method in ("proposed", "comp1")
        for seed in (0, 1):
            d = fake_run(root, "pomdp", method, seed, n_agents=4)
            labels = {"env": "pomdp", "method": method, "seed": seed, "actor": "leader_commnet" if method == "proposed" else "dnn",
                      "learns": learns, "worlds_seed": 20261218, "checkpoint_episodes": 40}
            episodes, per_step = [], []
            for policy in ("trained", "untrained") if learns else ("trained",):
                battery = (0.6, 0.8) if policy == "trained" else (0.2, 0.64)
                for e, sign in enumerate((-1, 1)):
                    row = {"episode": e, "view": "real", "return": 1000.0 + 100 * rank + seed + sign, "support_rate": 0.875,
                           "qos_total": 42.0, "overlap": 0.25, "energy_mean": battery[1], "energy_final": battery[0],
                           "discharged": 0.0, "leader_changed": 0.0, "policy": policy, **labels}
                    row.update({f"return_agent{m}": 100.0 + m - sign for m in range(4)})
                    row.update({f"qos_agent{m}": 10.0 + m - sign / 2 for m in range(4)})
                    episodes.append(row)
                per_step += [{"view": "real", "t": t, "served_by_agents": t / 5, "served_by_nonagents": 1.0,
                              **{f"served_agent{m}": t / 20 for m in range(4)}, "energy": battery[0] + (1 - battery[0]) * (1 - t / T),
                              "policy": policy, **labels} for t in range(T + 1)]
            pd.DataFrame(episodes).to_csv(d / "episodes.csv", index=False)
            if steps:
                pd.DataFrame(per_step).to_csv(d / "steps.csv", index=False)
    return root


def links(text: str) -> list[str]:
    return re.findall(r"\]\(([^)]+)\)", text)


def test_the_report_reads_a_results_folder_and_plays_nothing(tmp_path, monkeypatch):
    from uavmarl.evaluation import records

    def played(*args, **kwargs):
        raise AssertionError("the report played an episode")

    monkeypatch.setattr(records, "evaluate", played)
    monkeypatch.setattr(records, "play", played)
    folder = results_folder(tmp_path / "NAME")
    text = report.write_report([folder], tmp_path / "out", reps=200).read_text()
    titles = ["## Learning curves", "## Headline", "## Per-agent return", "## Does communication matter?",
              "## The orderings, tested", "## Every run", "## Aggregates over seeds (rliable)", "## Table IV",
              "## Residual energy", "## Per-agent figures"]
    positions = [text.index(t) for t in titles]
    assert positions == sorted(positions)
    for link in links(text):
        assert (tmp_path / "out" / link).is_file(), link
    # the seed is the unit: Proposed's seeds score 1300 and 1301, t(0.975, 1) = 12.706 -> ± 12.706 * 0.7071 / sqrt(2) = 6.35
    assert "| Proposed | 2 | 1300 / 1301 | 1300 ± 6 |" in text
    assert "| Proposed | 2 | 1300.5 [1300.0, 1301.0] | 1300.5 [1300.0, 1301.0] |" in text  # rliable: mean, IQM
    # Table IV: the mean over runs at t = 0, 5, ..., 40 beside the paper's, the Total row summing the listed steps
    assert "| 0 | 0.0 + 1.0 = 1.0 | 10 + 8 = 18 |" in text
    assert "| Total | 36.0 + 9.0 = 45.0 | 152 + 40 = 192 |" in text
    # residual energy: 0.6 against 0.2 at the end (+200 %), 0.8 against 0.64 on average (+25 %); none for a reference
    assert "| pomdp | Proposed | 0.600 | 0.200 | +200.0 % | 0.800 | 0.640 | +25.0 % |" in text
    assert "| pomdp | Spread (reference) | 0.600 |" not in text
    assert "(figures/pomdp_proposed_served.png)" in text and "(figures/pomdp_return.png)" in text


@pytest.mark.slow
def test_a_folder_collected_before_steps_were_kept_is_reported_without_table_iv(tmp_path):
    text = report.write_report([results_folder(tmp_path / "old", steps=False)], tmp_path / "out", reps=50).read_text()
    assert "no `steps.csv`" in text and "## Table IV:" not in text and "| Proposed | 2 | 1300 / 1301 | 1300 ± 6 |" in text


@pytest.mark.slow
def test_a_report_of_a_missing_or_empty_folder_fails_clearly(tmp_path):
    (tmp_path / "empty").mkdir()
    for folder, why in (("nope", "no such folder"), ("empty", "no run in this folder holds")):
        proc = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "report", str(tmp_path / folder),
                               "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2 and why in proc.stderr, proc.stderr
    assert not (tmp_path / "out" / "report.md").exists()


@pytest.mark.slow
def test_rliable_aggregates_against_hand_computations(tmp_path):
    import numpy as np

    state = np.random.get_state()
    scores = {"x": [3.0, 4.0], "y": [1.0, 2.0, 3.0], "z": [float(v) for v in range(1, 9)]}
    agg = aggregates.aggregate(scores, reps=300, seed=1)
    assert np.array_equal(np.random.get_state()[1], state[1])  # numpy's global generator left as it was
    again = aggregates.aggregate(scores, reps=300, seed=1)
    assert agg.iqm == again.iqm and agg.improvement == again.improvement  # seeded: reproducible
    assert agg.iqm["z"].value == pytest.approx(4.5)  # the middle half of 1..8: mean of 3, 4, 5, 6
    assert agg.mean["y"].value == pytest.approx(2.0)
    # P(x > y): of the 6 pairs, 5 wins and one tie (3 = 3) -> 5.5 / 6
    assert agg.improvement[("x", "y")].value == pytest.approx(5.5 / 6)
    assert list(agg.improvement) == [("x", "y"), ("x", "z"), ("y", "z")]
    for e in (*agg.iqm.values(), *agg.mean.values(), *agg.improvement.values()):
        assert e.low <= e.value <= e.high
    # profiles: the fraction of runs above each threshold, from 1 below every score to 0 above
    for m, v in scores.items():
        p = agg.profiles[m]
        assert p[0] == 1.0 and p[-1] == 0.0 and np.all(np.diff(p) <= 0)
        assert p == pytest.approx([np.mean(np.array(v) > t) for t in agg.taus])
        lo, hi = agg.profile_cis[m]
        assert np.all(lo <= p + 1e-12) and np.all(p <= hi + 1e-12)
    figs = [aggregates.interval_figure(agg, tmp_path / "i.png", labels={}, colors={}, title="t", score="s"),
            aggregates.profile_figure(agg, tmp_path / "p.png", labels={}, colors={}, title="t", score="s"),
            aggregates.improvement_figure(agg, tmp_path / "q.png", labels={}, title="t")]
    assert png_size(figs[1]) == px(aggregates.PROFILE_SIZE)
    assert png_size(figs[0])[1] > png_size(aggregates.interval_figure(
        aggregates.aggregate({"x": [1.0]}, reps=10), tmp_path / "one.png", labels={}, colors={}, title="t", score="s"))[1]


def test_claim_verdicts_against_hand_computations():
    # [10, 11, 12] and [4, 5, 6]: difference 6, each side's variance of the mean 1/3, Welch's
    # dof (2/3)^2 / (2 * (1/3)^2 / 2) = 4, t(0.975, 4) = 2.776, so the interval is 6 ± 2.776 * sqrt(2/3) = 6 ± 2.267
    more, level = paper.Claim("return", "pomdp", "x", "y", ">", ""), paper.Claim("return", "fomdp", "x", "y", "≈", "")
    x = [10.0, 11.0, 12.0]
    shown = claims.judge(more, x, [4.0, 5.0, 6.0])
    assert shown.outcome == "shown" and shown.runs == (3, 3) and shown.p_higher == 1.0
    assert shown.higher.mean == pytest.approx(11.0) and shown.higher.ci == pytest.approx(4.302653 / math.sqrt(3))
    assert shown.diff.mean == pytest.approx(6.0) and shown.diff.ci == pytest.approx(2.776445 * math.sqrt(2 / 3))
    assert claims.judge(more, [4.0, 5.0, 6.0], x).outcome == "reversed"
    near = claims.judge(more, x, [8.0, 9.0, 10.0])  # 2 ± 2.267: the interval holds 0
    assert near.outcome == "not separated" and near.p_higher == pytest.approx(8.5 / 9)  # 8 wins and a tie (10 vs 10)
    # P(x > y) over the 9 pairs: 3 wins against 9, a win and a tie against 11, none against 13 -> 4.5 / 9
    assert claims.judge(more, x, [9.0, 11.0, 13.0]).p_higher == pytest.approx(0.5)
    # "≈": level only when the whole interval lies within ± 20 of 0
    assert claims.judge(level, x, [8.0, 9.0, 10.0]).outcome == "level (within ± 20)"  # |2| + 2.267 < 20
    assert claims.judge(level, [30.0, 31.0, 32.0], [8.0, 9.0, 10.0]).outcome == "not level"  # 22 ± 2.267 excludes 0
    wide = claims.judge(level, [0.0, 20.0, 40.0], [10.0, 11.0, 12.0])  # 9 ± 2.776 * sqrt(400/3 + 1/3) = 9 ± 32.1
    assert wide.outcome == "not separated"  # neither level within the bound nor apart
    assert claims.judge(paper.Claim("support_rate", "fomdp", "x", "y", "≈", ""), x, x).outcome == "not separated"  # no bound
    assert claims.judge(more, x, [1.0]).outcome == "not tested"  # one run: no CI


def test_claims_tested_only_where_the_sweep_has_both_methods():
    remember(("proposed", "pomdp"), ("comp1", "pomdp"))
    df = pd.DataFrame([{"env": "pomdp", "method": m, "seed": i, "run": f"{m}_{i}", "view": "real", "return": v, "support_rate": 0.5}
                       for m, values in (("proposed", [3.0, 4.0]), ("comp1", [1.0, 2.0])) for i, v in enumerate(values)]
                      + [{"env": "fomdp", "method": "proposed", "seed": 0, "run": "f", "view": "real", "return": 5.0, "support_rate": 0.5}])
    rows = [line for line in tables.claims(df, paper.CLAIMS) if line.startswith("| POMDP") or line.startswith("| FOMDP")]
    assert [r.split(" | ")[1] for r in rows] == ["Proposed > Comp1 (return)", "Proposed > Comp1 (support_rate)"]
    assert {(c.env, c.higher, c.lower) for c in paper.CLAIMS if c.metric == "return"} >= {
        ("pomdp", "proposed", "comp1"), ("pomdp", "proposed", "comp2"), ("pomdp", "comp1", "comp2")}
    assert all(c.relation in (">", "≈") for c in paper.CLAIMS)


def test_load_run_records_unreadable_rows(tmp_path):
    d = fake_run(tmp_path, "pomdp", "proposed", 0)
    with open(d / "metrics.csv", "a") as f:
        f.write("1,2\nx,train/return,1\n16,train/return,nan-ish\n16,train/ret")
    r = load_run(d)
    assert len(r.problems) == 1 and "4 unreadable row(s)" in r.problems[0] and str(d / "metrics.csv") in r.problems[0]
    assert r.metrics["train/return"][16] == pytest.approx((16 + 0 + 6) / 10) and r.episodes == 40 and r.trained == 40


def test_the_intervals_match_hand_computed_t_intervals():
    """uavmarl.evaluation.stats against the textbook formulas: the mean's t interval, Welch's with
    its Welch–Satterthwaite degrees of freedom, the paired one on the differences."""
    import math

    import scipy.stats

    from uavmarl.evaluation.stats import paired_ci95, welch_ci95

    a, b = [1.0, 2.0, 4.0, 7.0], [2.0, 2.5, 3.0]
    mean, half = mean_ci95(a)  # s = sqrt(7), t(0.975, 3) = 3.1824
    assert mean == 3.5 and half == pytest.approx(scipy.stats.t.ppf(0.975, 3) * math.sqrt(7) / 2)
    va, vb = 7 / 4, 0.25 / 3
    dof = (va + vb) ** 2 / (va**2 / 3 + vb**2 / 2)
    assert welch_ci95(a, b) == pytest.approx((3.5 - 2.5, scipy.stats.t.ppf(0.975, dof) * math.sqrt(va + vb)))
    d = [x - y for x, y in zip(a[:3], b)]  # -1, -0.5, 1
    assert paired_ci95(a[:3], b) == pytest.approx(mean_ci95(d))
    assert mean_ci95([5.0]) == (5.0, 0.0) and mean_ci95([2.0, 2.0]) == (2.0, 0.0)
    assert math.isnan(welch_ci95([1.0], b)[1]) and welch_ci95([1.0, 1.0], [3.0, 3.0]) == (-2.0, 0.0)


def test_a_reference_policys_line_is_in_both_panels_of_a_curve(tmp_path):
    """A reference policy logs its greedy episodes only; its level is the line of the training panel
    too (the same policy explores nothing)."""
    from matplotlib.figure import Figure

    from uavmarl.evaluation.curves import plot_lines

    oracle = Run(tmp_path, "planner", "pomdp", 0, {"eval/return": {0: 1100.0, 64: 1110.0}}, algorithm="planner")
    for name in ("eval/return", "train/return"):
        ax = Figure().subplots()
        assert plot_lines(ax, {"planner": [oracle]}, name, "pomdp", [])
        (line,) = ax.get_lines()
        assert list(line.get_ydata()) == [1105.0, 1105.0]


@pytest.mark.slow
def test_every_figure_of_the_report_lists_its_series_beside_the_data_in_distinct_colours(tmp_path, monkeypatch):
    """Each figure the report draws (curves, binned, per agent, aggregates, energy, the group figures)
    passes the figure check of the doc figures: every labelled series in a legend, no legend over
    the data, no two series confusable for a colour-blind reader."""
    from uavmarl.evaluation import plots_episode
    from uavmarl.evaluation.style import figure_problems

    drawn, save = {}, plots_episode.save_png

    def keep(fig, path):
        drawn[Path(path).name] = fig
        return save(fig, path)

    for module in (plots_episode, curves, aggregates):
        monkeypatch.setattr(module, "save_png", keep)
    report.write_report([results_folder(tmp_path / "res")], tmp_path / "out", reps=50)
    assert len(drawn) >= 15 and any("binned" in n for n in drawn) and any("profile" in n for n in drawn)
    problems = {name: p for name, fig in drawn.items() if (p := figure_problems(fig))}
    assert problems == {}, "\n".join(f"{k}: {v}" for k, v in problems.items())
