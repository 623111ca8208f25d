"""The observability map (uavmarl.evaluation.observability): the radius of each scenario, the gain
as a paired difference over seeds with Welch's CI beside it (hand-computed), the verdicts, and
the tables and figure drawn from a results table."""
from __future__ import annotations

import math

import pandas as pd
import pytest
import scipy.stats
from PIL import Image
from repo import remember

from uavmarl.evaluation import observability as obs


def test_the_radius_of_each_scenario_comes_from_its_runs():
    remember(*(("ctde_dnn", e) for e in ("pomdp_r700", "pomdp_r1000", "pomdp_r1400", "pomdp", "fomdp")))
    assert [obs.radius_of(e) for e in ("pomdp_r700", "pomdp_r1000", "pomdp_r1400", "pomdp")] == [700.0, 1000.0, 1400.0, 2100.0]
    assert math.isinf(obs.radius_of("fomdp")) and obs.radius_text(math.inf) == "full" and obs.radius_text(1000.0) == "1,000 m"
    with pytest.raises(ValueError, match="no run read records the visibility radius"):
        obs.radius_of("pomdp+obs_radius_m=700.0")


def test_the_difference_is_paired_by_seed_with_welch_beside_it():
    a = pd.Series([10.0, 12.0, 14.0], index=[1, 2, 3])
    b = pd.Series([9.0, 9.0, 13.0, 50.0], index=[1, 2, 3, 4])  # seed 4 has no pair
    d = obs.difference(a, b)
    # paired on seeds 1-3: differences 1, 3, 1: mean 5/3, sd sqrt(4/3), t_{0.975, 2} = 4.3027
    assert d.seeds == 3 and d.mean == pytest.approx(5 / 3)
    assert d.paired == pytest.approx(4.302653 * math.sqrt(4 / 3) / math.sqrt(3), rel=1e-5)
    # Welch on all of each: var(a) = 4 over 3 seeds; b's mean 20.25, var(b) = (2 * 11.25^2 + 7.25^2 + 29.75^2) / 3 over 4
    vb = (2 * 11.25**2 + 7.25**2 + 29.75**2) / 3
    se = math.sqrt(4 / 3 + vb / 4)
    dof = se**4 / ((4 / 3) ** 2 / 2 + (vb / 4) ** 2 / 3)
    assert d.welch == pytest.approx(scipy.stats.t.ppf(0.975, dof) * se)


def test_two_sweeps_on_different_seeds_differ_by_their_means_judged_on_welch():
    a = pd.Series([10.0, 12.0, 14.0], index=[1, 2, 3])
    b = pd.Series([1.0, 3.0], index=[7, 8])
    d = obs.difference(a, b)
    # means 12 and 2; Welch: var(a) = 4 over 3, var(b) = 2 over 2: se = sqrt(4/3 + 1) = 1.528,
    # dof = se^4 / ((4/3)^2 / 2 + 1^2 / 1) = 5.444 / 1.889 = 2.882
    se = math.sqrt(4 / 3 + 1)
    assert d.seeds == 0 and d.mean == pytest.approx(10.0) and math.isnan(d.paired)
    assert d.welch == pytest.approx(scipy.stats.t.ppf(0.975, se**4 / ((4 / 3) ** 2 / 2 + 1)) * se)
    assert d.verdict == "ahead, Welch" and obs.half_text(d.paired) == "—"
    assert obs.Difference(-3.0, math.nan, 5.0, 0).verdict == "not separated, Welch (within ± 8 at 95 %)"
    assert obs.difference(a, b.iloc[:1]).verdict == "no CI"  # one seed on a side, none paired


@pytest.mark.parametrize("mean,half,seeds,verdict", [
    (30.0, 10.0, 5, "ahead"), (-30.0, 10.0, 5, "behind"),
    (5.0, 12.0, 5, "not separated at 5 seeds (within ± 17 at 95 %)"),
    (-5.0, 12.0, 5, "not separated at 5 seeds (within ± 17 at 95 %)"), (30.0, 0.0, 1, "1 seed: no CI"),
])
def test_a_verdict_says_level_only_with_its_bound(mean, half, seeds, verdict):
    assert obs.Difference(mean, half, math.nan, seeds).verdict == verdict


def _table() -> pd.DataFrame:
    """Two scenarios x two methods x three seeds x two worlds; the shuffled view costs Proposed 10 %."""
    remember(*((m, e) for m in ("proposed_all", "ctde_dnn_all", "ctde_dnn") for e in ("pomdp_r700", "fomdp")))
    rows = []
    for env, base in (("pomdp_r700", 800.0), ("fomdp", 900.0)):
        for method, gain in (("proposed_all", 30.0), ("ctde_dnn_all", 0.0)):
            for seed in (300, 301, 302):
                for episode in (0, 1):
                    ret = base + gain + seed - 300 + episode
                    common = dict(env=env, method=method, seed=seed, run=f"{env}/{method}_{seed}", policy="trained",
                                  episode=episode, support_rate=0.9, learns=True)
                    hears = method == "proposed_all"
                    rows.append(dict(common, view="real", leader_changed=0.0, followers_changed=0.0,
                                     leader_influence=0.2 if hears else 0.0, follower_influence=0.0, **{"return": ret}))
                    rows.append(dict(common, view="shuffled", leader_changed=0.5 if hears else 0.0, followers_changed=0.0,
                                     leader_influence=math.nan, follower_influence=math.nan,
                                     **{"return": ret * (0.9 if hears else 1.0)}))
    return pd.DataFrame(rows)


def test_the_tables_of_the_map(tmp_path):
    text = obs.render(_table())
    # Proposed at 700 m: seeds 830.5, 831.5, 832.5 (sd 1, t_{0.975, 2} sd / sqrt 3 = 2.5); each run's two worlds
    # 1 apart: 1.96 * 0.707 / sqrt 2 = 0.98; the gain 30 on every seed, Welch 2.776 * sqrt(2/3) = 2.27 (4 dof)
    assert "| 700 m | pomdp_r700 | Proposed (A: all) | 3 | 832 ± 2 | ± 1 |" in text
    assert "| full | fomdp | CTDE-DNN (A: all) | 3 | 902 ± 2 | ± 1 |" in text
    assert "| 700 m | Proposed (A: all) − CTDE-DNN (A: all) | +30.0 | ± 0.0 | ± 2.3 | ahead |" in text
    assert "| 700 m | Proposed (A: all) | 3 | 10.0 ± 0.0 | 50.0 ± 0.0 | 0.0 ± 0.0 | 0.200 ± 0.000 |" in text
    assert text.index("700 m") < text.index("| full |")  # radii in order, full observability last
    png = obs.figure(_table(), tmp_path / "map.png")
    assert Image.open(png).size == (1045, 715)  # 9.5 x 6.5 in at 110 dpi: the legends beside the panels


def test_the_figure_draws_its_points_and_writes_them_beside_it(tmp_path):
    points = obs.figure_points(_table())
    assert set(points["panel"]) == {"return", "gain"}
    gain = points[points["panel"] == "gain"]
    assert gain["series"].tolist() == ["proposed_all - ctde_dnn_all"] * 2 and gain["mean"].tolist() == pytest.approx([30.0, 30.0])
    obs.figure(_table(), tmp_path / "map.png")
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "map.csv"), points, check_exact=False, rtol=1e-5, check_dtype=False)


def test_a_communicating_method_is_also_set_against_the_best_control_of_each_radius():
    """With two controls at a radius (CTDE-DNN at its own-row critic, 20 below Proposed; CTDE-DNN under
    the crediting critic, 30 below), the best-control row uses the higher one."""
    df = _table()
    own = df[df["method"] == "ctde_dnn_all"].assign(method="ctde_dnn", run=lambda d: d["run"] + "_own")
    own["return"] += 10.0
    both = pd.concat([df, own], ignore_index=True)
    assert obs.best_control(both[both["env"] == "fomdp"]) == "ctde_dnn"
    assert obs.best_control(df[df["env"] == "fomdp"]) == "ctde_dnn_all" and obs.best_control(df.iloc[:0]) is None
    text = obs.render(both)
    assert "| full | Proposed (A: all) − CTDE-DNN (best control) | +20.0 |" in text
    assert "| full | Proposed (A: all) − CTDE-DNN (A: all) | +30.0 |" in text
