"""The side-by-side view at equal frames and equal wall time (uavmarl.evaluation.budget) on a
hand-written results folder: a run's training clock from ``time/train_s`` or rebuilt from
``time/fps``, frames/s, the return at the shortest method's median time, the figure."""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
import scipy.stats
from omegaconf import OmegaConf
from repo import recorded, run_script

from uavmarl.evaluation import budget

T, EPISODES = 10, 40  # steps per episode, episodes per run: 400 frames


def run_folder(root: Path, method: str, seed: int, *, algorithm: str, fps: float | None, train_s=None, test: float) -> Path:
    """One run: evaluations at steps 0, 20, 40 of returns 500, 600 + seed, 700 + seed; iterations of
    20 episodes (200 frames) at ``fps`` or a hand-given ``time/train_s``; two test episodes of mean ``test``."""
    d = root / f"{method}_seed{seed}"
    d.mkdir(parents=True)
    cfg = OmegaConf.merge(recorded(method), {"seed": seed, "env": {"episode_steps": T}, "method": {"algorithm": algorithm},
                                             "trainer": {"episodes": EPISODES}})
    (d / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    lines = ["step,name,value", "0,eval/return,500"]
    for step in (20, 40):
        lines.append(f"{step},eval/return,{500 + 5 * step + seed}")
        if fps is not None:
            lines.append(f"{step},time/fps,{fps}")
        if train_s is not None:
            lines.append(f"{step},time/train_s,{train_s[step]}")
    (d / "metrics.csv").write_text("\n".join(lines) + "\n")
    labels = dict(env="pomdp", method=method, seed=seed, policy="trained", view="real", learns=algorithm != "random",
                  worlds_seed=20261218)
    pd.DataFrame([{"episode": e, "return": test + s, "support_rate": 0.5, **labels} for e, s in enumerate((-1, 1))]
                 ).to_csv(d / "episodes.csv", index=False)
    return d


@pytest.fixture
def folder(tmp_path) -> Path:
    root = tmp_path / "results" / "side"
    for seed in (0, 1):  # "fast": 100 frames/s, so 2 s per iteration; "slow": its own clock, 10 s and 30 s
        run_folder(root, "comp1", seed, algorithm="iql", fps=100.0, test=800.0 + seed)
        run_folder(root, "proposed", seed, algorithm="ctde_sac", fps=None, train_s={20: 10.0, 40: 30.0}, test=900.0 + 2 * seed)
    run_folder(root, "random", 0, algorithm="random", fps=5000.0, test=400.0)  # does not train: left out
    return root


def test_the_clock_is_train_s_or_the_iterations_frames_over_fps(folder):
    side = budget.runs_table((folder,)).set_index("run")
    assert sorted(side.index) == ["comp1_seed0", "comp1_seed1", "proposed_seed0", "proposed_seed1"]
    fast, slow = side.loc["comp1_seed0"], side.loc["proposed_seed1"]
    assert fast["frames"] == slow["frames"] == EPISODES * T
    assert fast["seconds"] == pytest.approx(2 * 200 / 100.0) and fast["fps"] == pytest.approx(400 / 4.0)
    assert slow["seconds"] == 30.0 and slow["fps"] == pytest.approx(400 / 30.0)
    assert slow["curve"] == [(0, 0.0, 500.0), (200, 10.0, 601.0), (400, 30.0, 701.0)]  # (frames, seconds, return)
    assert slow["test"] == 902.0
    assert budget.at_time(slow["curve"], 29.9) == 601.0 and budget.at_time(slow["curve"], 30.0) == 701.0
    assert math.isnan(budget.at_time([(200, 10.0, 601.0)], 5.0))


def test_the_table_sets_the_methods_side_by_side_at_the_shortest_and_at_proposeds_median_time(folder):
    text = budget.render(budget.runs_table((folder,)))
    side, against = text.split("\n\n")
    rows = {line.split(" | ")[0].lstrip("| "): line.split(" | ") for line in side.splitlines()[2:]}
    assert set(rows) == {"Comp1", "Proposed"}  # the reference does not train
    assert "evaluation return at 0.1 min | evaluation return at 0.5 min |" in side  # Comp1's 4 s, Proposed's 30 s
    comp1, proposed = rows["Comp1"], rows["Proposed"]
    assert comp1[1:6] == ["2", "fp32", "400", "0.1 (0.1–0.1)", "100"] and proposed[4] == "0.5 (0.5–0.5)"
    # at 4 s: Comp1 at its end (700 and 701), Proposed before its first iteration (the untrained 500)
    assert comp1[7].startswith("700") and proposed[7] == "500 ± 0"
    assert proposed[8].startswith("700") and comp1[8].startswith("700")  # at 30 s both at their end: 700 and 701
    assert proposed[6].startswith("901 ± ")  # the test worlds: 900 and 902 over seeds
    assert [line.split(" | ")[0] for line in against.splitlines()[2:]] == ["| Comp1"]  # then each against Proposed
    assert budget.render(pd.DataFrame(columns=["method"])).startswith("(no run")


def test_each_method_is_set_against_proposed_by_the_welch_interval_of_the_difference(folder):
    side = budget.runs_table((folder,))
    head, _, comp1 = budget.differences(side)
    assert "test return, Proposed − method (Welch 95 %)" in head and "evaluation return at 0.5 min" in head
    cells = comp1.strip("| ").split(" | ")
    # test return 901 - 800.5; Welch: variances 2 and 0.5 over 2 seeds each, 1.47 degrees of freedom
    va, vb = 2 / 2, 0.5 / 2
    dof = (va + vb) ** 2 / (va**2 + vb**2)
    half = scipy.stats.t.ppf(0.975, dof) * math.sqrt(va + vb)
    assert cells[:4] == ["Comp1", "2 / 2", f"+100 ± {half:.0f}", "Proposed ahead"]
    assert cells[4:] == [f"+0 ± {scipy.stats.t.ppf(0.975, 2) * math.sqrt(0.5):.0f}", "not separated"]  # 700/701 each at 30 s
    assert budget.differences(side[side["method"] != "proposed"]) == []


def test_the_figure_draws_its_points_and_writes_them_beside_it(folder, tmp_path):
    side = budget.runs_table((folder,))
    points = budget.figure_points(side)
    curve = points[(points["panel"] == "minutes") & (points["series"] == "proposed") & (points["kind"] == "curve")]
    assert len(curve) == budget.GRID and curve["x"].iloc[-1] == pytest.approx(0.5)  # up to 30 s
    assert curve["mean"].iloc[-1] == pytest.approx(700.5) and curve["seeds"].iloc[0] == 2
    test = points[(points["panel"] == "frames") & (points["kind"] == "test")].set_index("series")
    assert test.loc["comp1", "x"] == pytest.approx(400 / 1e6) and test.loc["comp1", "mean"] == pytest.approx(800.5)
    png = budget.figure(side, tmp_path / "side.png")
    assert png.stat().st_size > 10_000
    pd.testing.assert_frame_equal(pd.read_csv(png.with_suffix(".csv")), points, check_exact=False, rtol=1e-5)


def test_the_budget_command_prints_the_table_and_draws_the_figure(folder, tmp_path, capsys):
    png = tmp_path / "fig.png"
    assert run_script("results", "budget", str(folder), "--figure", str(png)) == 0
    printed = capsys.readouterr().out
    assert "| Comp1 | 2 | fp32 | 400 |" in printed and f"figure: {png}" in printed and png.is_file()
