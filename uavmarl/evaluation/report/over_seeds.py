"""Aggregates over seeds: each run's mean greedy return as its score; per env the mean with its
Student-t CI and rliable's IQM, mean, performance profile and probability of improvement
(uavmarl/evaluation/aggregates.py)."""
from __future__ import annotations

from uavmarl.evaluation import aggregates, views
from uavmarl.evaluation.aggregates import Aggregates, Estimate
from uavmarl.evaluation.curves import colour_of
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import by_env, env_title, image, label, pm
from uavmarl.evaluation.runs import Stat
from uavmarl.evaluation.views import markdown

TITLE = "## Aggregates over seeds (rliable)"


def interval(e: Estimate, fmt: str) -> str:
    return f"{e.value:{fmt}} [{e.low:{fmt}}, {e.high:{fmt}}]"


def improvement(agg: Aggregates, x: str, y: str) -> str:
    """P(x > y) from the pair stored in either order (P(y > x) = 1 - P(x > y), ties counting one half)."""
    if x == y:
        return "—"
    if (x, y) in agg.improvement:
        return interval(agg.improvement[(x, y)], ".2f")
    e = agg.improvement[(y, x)]
    return interval(Estimate(1 - e.value, 1 - e.high, 1 - e.low), ".2f")


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           f"A run's score is its mean greedy return over the {ctx.episodes} evaluation episodes above; per env, over "
           "the runs (seeds) of each method: the mean with its 95 % Student-t CI (`scipy.stats.t`), and rliable's "
           "aggregates (Agarwal et al., 2021): the mean and the interquartile mean (IQM, the mean of the middle 50 % "
           f"of runs) with 95 % stratified-bootstrap CIs ({ctx.reps} resamples, seed {ctx.seed}), the performance "
           "profile (the fraction of runs scoring above τ) and the probability of improvement P(X > Y) that a run of "
           "X scores above a run of Y (Mann-Whitney U / (n_X n_Y); ties count one half).", ""]
    envs = by_env(ctx.records.groups)
    runs = views.per_run(ctx.records.episodes) if envs else None
    for env, methods in envs:
        scores = {m: runs[(runs["env"] == env) & (runs["method"] == m)]["return"].tolist() for m in methods}
        agg = aggregates.aggregate(scores, reps=ctx.reps, seed=ctx.seed)
        labels = {m: label(m) for m in scores}
        rows = [[labels[m], str(len(v)), pm(Stat.of(v), ".1f"), interval(agg.mean[m], ".1f"), interval(agg.iqm[m], ".1f")]
                for m, v in scores.items()]
        out += [f"### {env_title(env)}", ""]
        out += markdown(["method", "runs", "mean ± 95 % t-CI", "mean [95 % bootstrap CI]", "IQM [95 % bootstrap CI]"], rows)
        if agg.improvement:
            out += ["", "P(row > column), 95 % bootstrap CI:", ""]
            out += markdown(["X \\ Y", *labels.values()], [[labels[x]] + [improvement(agg, x, y) for y in scores] for x in scores])
        out.append("")
        what = f"{env_title(env)}: greedy return per run"
        kw = dict(labels=labels, colors={m: colour_of(m) for m in scores}, score="return per episode")
        figs = [(aggregates.interval_figure(agg, ctx.fig_dir / f"{env}_iqm.png", title=what, **kw), "IQM and mean"),
                (aggregates.profile_figure(agg, ctx.fig_dir / f"{env}_profile.png", title=what, **kw), "performance profile")]
        if agg.improvement:
            figs.append((aggregates.improvement_figure(agg, ctx.fig_dir / f"{env}_improvement.png", labels=labels, title=what),
                         "probability of improvement"))
        for path, caption in figs:
            out += image(path, f"{env}: {caption}", f"{env_title(env)}: {caption} (rliable)", ctx.paths)
    if not envs:
        out += ["No evaluation result.", ""]
    return out
