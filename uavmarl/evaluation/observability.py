"""The observability map: the team return against the visibility radius per method, and what
communication earns at each radius (docs/results.md, "When does communication help?").

Input: the results table (:func:`uavmarl.evaluation.tables.load`) of one results folder per
scenario (``results/map_quick_r700``, ...). A scenario's radius is read from its file
``configs/env/<name>.yaml`` (``inf`` where ``observability: full``). The seed is the unit: each run
is one value, its mean over the test worlds.

- **levels**: mean ± 95 % Student-t CI over seeds, beside the world-sampling error of one run's
  mean (1.96 × the spread over the test worlds / √worlds, averaged over the seeds);
- **gains**: a method minus its control (:data:`GAINS`) at the same radius, paired on the same
  test worlds by seed: the mean of the per-seed differences ± its t-CI, with Welch's CI beside it.
  The verdict is "ahead" or "behind" when the paired CI excludes 0, otherwise "not separated at
  n seeds (within ± X at 95 %)", X the larger end of the CI in absolute value. Two sweeps on
  different seeds pair on none: their gain is the difference of the means, judged on Welch's CI;
- **listening**: the team's cost of the shuffled view (the leader hears another world's agents;
  % of the real return), the leader's and the followers' actions that view changes, and the
  causal influence of what the leader hears on the leader and on the followers (nats;
  :mod:`uavmarl.evaluation.records`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from uavmarl.evaluation.shown import colour_of, label_of, radius_of
from uavmarl.evaluation.stats import mean_ci95, paired_ci95, welch_ci95
from uavmarl.evaluation.style import legend_beside
from uavmarl.evaluation.views import markdown, mean_pm, per_run, select

CONTROL = "ctde_dnn_all"  # no communication, the crediting critic
# (method, control): the gains the map reports, where the folders hold both: against the same critic
# without communication; the per-actor critic's Proposed against CTDE-DNN at its own critic (every
# advantage on the own row: for DNN actors, what each actor reads) and what that critic gives the
# control; the broadcast over the leader alone; and what the centralised critic earns over
# independent learners (the last three in the table only). Under the heard critic (critic.advantage: heard)
# CTDE-DNN's critic is the own-row one, so ctde_dnn is the same critic without communication
HEARD = (("proposed_heard", "ctde_dnn"), ("broadcast_heard", "ctde_dnn"), ("comp2_heard", "ctde_dnn"))
# what each candidate critic costs CTDE-DNN against its own-row critic (docs/decisions.md, "A critic that credits hearing")
CRITIC_COSTS = tuple(("ctde_dnn", f"ctde_dnn_{c}") for c in ("all_per_agent", "attention", "all_norm", "norm"))
GAINS = (("proposed_all", CONTROL), ("broadcast", CONTROL), ("comp2_all", CONTROL), ("proposed_actor", CONTROL),
         ("proposed_actor", "ctde_dnn"), *HEARD, ("ctde_dnn", CONTROL), *CRITIC_COSTS, ("broadcast", "proposed_all"),
         (CONTROL, "comp1"))
# the gains the figure draws: each method's communication against CTDE-DNN at the same critic
FIGURE_GAINS = (("proposed_all", CONTROL), ("broadcast", CONTROL), ("comp2_all", CONTROL), ("proposed_actor", "ctde_dnn"), *HEARD)
ORDER = ("proposed_heard", "broadcast_heard", "comp2_heard", "proposed_all", "broadcast", "ctde_dnn_all", "comp2_all",
         "proposed_actor", "ctde_dnn", "comp1")
# the controls that do not communicate (CTDE-DNN under each critic): a communicating method's claim is
# against the best of those a radius holds, the one with the higher mean there (chosen on the same seeds,
# so the comparison leans against the method)
CONTROLS = ("ctde_dnn", CONTROL, *(c for _, c in CRITIC_COSTS))


def radius_text(radius: float) -> str:
    return "full" if math.isinf(radius) else f"{radius:,.0f} m"


def _methods(df: pd.DataFrame) -> list[str]:
    return sorted(set(df["method"]), key=lambda m: (ORDER.index(m) if m in ORDER else len(ORDER), m))


def _seeds(df: pd.DataFrame, view: str = "real") -> pd.DataFrame:
    runs = per_run(df, view=view)
    runs["radius"] = runs["env"].map(radius_of)
    return runs


@dataclass
class Difference:
    """``a - b`` over seeds: the paired mean and CI half-width (by seed), Welch's half-width, the seeds
    paired. Runs on different seeds (two sweeps side by side) pair on none: the mean is then the
    difference of the means, the paired half-width NaN, and the verdict rests on Welch's interval."""

    mean: float
    paired: float
    welch: float
    seeds: int

    @property
    def verdict(self) -> str:
        half, how = (self.paired, "") if self.seeds else (self.welch, ", Welch")
        lo, hi = self.mean - half, self.mean + half
        if self.seeds == 1:
            return "1 seed: no CI"
        if math.isnan(half):  # unpaired, and a side with one seed
            return "no CI"
        if lo > 0:
            return f"ahead{how}"
        if hi < 0:
            return f"behind{how}"
        at = f" at {self.seeds} seeds" if self.seeds else ""
        return f"not separated{at}{how} (within ± {max(abs(lo), abs(hi)):.0f} at 95 %)"


def difference(a: pd.Series, b: pd.Series) -> Difference:
    """``a - b`` for two per-seed series indexed by seed, paired on the seeds both hold (none: unpaired)."""
    both = a.index.intersection(b.index)
    unpaired, welch = welch_ci95(a.tolist(), b.tolist())
    mean, paired = paired_ci95(a[both].tolist(), b[both].tolist()) if len(both) else (unpaired, math.nan)
    return Difference(mean, paired, welch, len(both))


def half_text(half: float) -> str:
    """``± h`` of a half-width, ``—`` where there is none (a difference of unpaired runs)."""
    return "—" if math.isnan(half) else f"± {half:.1f}"


def levels(df: pd.DataFrame) -> list[str]:
    """Team return per radius and method: mean ± t-CI over seeds, and the world-sampling error."""
    seeds, rows = _seeds(df), []
    worlds = select(df).groupby(["env", "method", "run"])["return"].agg(lambda r: 1.96 * r.std() / math.sqrt(len(r)))
    for (radius, env), by_env in seeds.groupby(["radius", "env"], sort=True):
        for method in _methods(by_env):
            r = by_env[by_env["method"] == method]
            rows.append([radius_text(radius), env, label_of(method), str(len(r)), mean_pm(r["return"]),
                         f"± {worlds.loc[env, method].mean():.0f}", mean_pm(r["support_rate"], ".3f")])
    return markdown(["radius", "scenario", "method", "seeds", "return", "world sampling (95 %)", "τ"], rows) + [""]


def best_control(by_env: pd.DataFrame) -> str | None:
    """Of :data:`CONTROLS`, the one with the highest mean return in ``by_env`` (one radius); None if none."""
    held = [c for c in CONTROLS if (by_env["method"] == c).any()]
    return max(held, key=lambda c: by_env.loc[by_env["method"] == c, "return"].mean()) if held else None


COMMUNICATING = tuple(dict.fromkeys(m for m, c in GAINS if c in CONTROLS and m not in CONTROLS))


def against_best(df: pd.DataFrame) -> list[tuple[float, str, str, Difference]]:
    """Per radius, each communicating method the folders hold against the :func:`best_control` there:
    ``(radius, method, control, difference)``, the science's question (docs/results.md)."""
    out = []
    for radius, by_env in _seeds(df).groupby("radius", sort=True):
        best = best_control(by_env)
        for method in COMMUNICATING if best else ():
            a, b = (by_env[by_env["method"] == m].set_index("seed")["return"] for m in (method, best))
            if len(a) and len(b):
                out.append((radius, method, best, difference(a, b)))
    return out


def gains(df: pd.DataFrame) -> list[str]:
    """Each gain of :data:`GAINS` per radius, then each communicating method of :data:`GAINS` against
    the :func:`best_control` there: paired and Welch CIs and the verdict."""
    seeds, rows = _seeds(df), []
    for radius, by_env in seeds.groupby("radius", sort=True):
        best = best_control(by_env)
        against_best = [(m, best, " (best control)") for m in dict.fromkeys(m for m, c in GAINS if c in CONTROLS and m not in CONTROLS)
                        if (m, best) not in GAINS]  # a pair the table already holds is not repeated
        for method, control, note in [(m, c, "") for m, c in GAINS] + (against_best if best else []):
            a, b = (by_env[by_env["method"] == m].set_index("seed")["return"] for m in (method, control))
            if len(a) and len(b):
                d = difference(a, b)
                rows.append([radius_text(radius), f"{label_of(method)} − {label_of(control)}{note}", f"{d.mean:+.1f}",
                             half_text(d.paired), half_text(d.welch), d.verdict])
    return markdown(["radius", "gain", "mean", "paired 95 %", "Welch 95 %", "verdict"], rows) + [""]


def listening(df: pd.DataFrame) -> list[str]:
    """Per radius and learning method: the shuffled view's cost to the team, the actions it changes,
    and the causal influence of what the leader hears (mean ± t-CI over seeds)."""
    real, rows = _seeds(df), []
    if not (df["view"] == "shuffled").any():
        return ["(no shuffled view in these results)", ""]
    shuffled = _seeds(df, view="shuffled").set_index("run")
    for radius, by_env in real.groupby("radius", sort=True):
        for method in _methods(by_env):
            r = by_env[by_env["method"] == method].set_index("run")
            if not r.index.isin(shuffled.index).all() or r.get("leader_influence", pd.Series(math.nan)).isna().all():
                continue  # no actor net to intervene on (Comp1), or results without the influence
            s = shuffled.loc[r.index]
            rows.append([radius_text(radius), label_of(method), str(len(r)),
                         mean_pm(100 * (r["return"] - s["return"]) / r["return"], ".1f"),
                         mean_pm(100 * s["leader_changed"], ".1f"), mean_pm(100 * s["followers_changed"], ".1f"),
                         mean_pm(r["leader_influence"], ".3f"), mean_pm(r["follower_influence"], ".3f")])
    return markdown(["radius", "method", "seeds", "team cost of the shuffle (%)", "leader's actions changed (%)",
                     "followers' actions changed (%)", "influence on the leader (nats)",
                     "influence on the followers (nats)"], rows) + [""]


SECTIONS = (("Team return against the visibility radius", levels), ("What communication earns", gains),
            ("Listening, measured by intervention", listening))


def render(df: pd.DataFrame) -> str:
    """The three tables of the map, as Markdown."""
    lines = []
    for title, view in SECTIONS:
        lines += [f"#### {title}", ""] + view(df)
    return "\n".join(lines).rstrip() + "\n"


def figure_points(df: pd.DataFrame) -> pd.DataFrame:
    """What :func:`figure` draws, one row per point: ``panel`` (``return`` or ``gain``), ``series``
    (the method, or ``method - control``), ``radius``, ``mean`` and ``half`` (the 95 % half-width
    over seeds; paired for a gain), ``seeds``."""
    seeds, rows = _seeds(df), []
    for method in _methods(seeds):
        for radius, g in seeds[seeds["method"] == method].groupby("radius"):
            mean, half = mean_ci95(g["return"].tolist())
            rows.append(("return", method, radius, mean, half, len(g)))
    for method, control in FIGURE_GAINS:
        for radius, g in seeds.groupby("radius"):
            a, b = (g[g["method"] == m].set_index("seed")["return"] for m in (method, control))
            if len(a) and len(b):
                d = difference(a, b)
                rows.append(("gain", f"{method} - {control}", radius, d.mean, d.paired, d.seeds))
    return pd.DataFrame(rows, columns=["panel", "series", "radius", "mean", "half", "seeds"])


def figure(df: pd.DataFrame, path: Path) -> Path:
    """Two panels over the radii (evenly spaced, full observability last): the team return per method
    with its 95 % band over seeds, and below it each gain of :data:`FIGURE_GAINS` with its paired
    95 % band; written to ``path`` (PNG), with its :func:`figure_points` beside it (``.csv``)."""
    points = figure_points(df)
    fig = draw_figure(points)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    points.to_csv(path.with_suffix(".csv"), index=False, float_format="%.6g")
    return path


def draw_figure(points: pd.DataFrame) -> Figure:
    """The figure of :func:`figure` from its points."""
    radii = sorted(set(points["radius"]))
    x = {r: i for i, r in enumerate(radii)}
    returns, gained = points[points["panel"] == "return"], points[points["panel"] == "gain"]
    colour = {m: colour_of(m) or f"C{i}" for i, m in enumerate(dict.fromkeys(returns["series"]))}
    fig = Figure(figsize=(9.5, 6.5), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    for method, p in returns.groupby("series", sort=False):
        xs, lo, hi = p["radius"].map(x), p["mean"] - p["half"], p["mean"] + p["half"]
        top.plot(xs, p["mean"], marker="o", color=colour[method], label=label_of(method))
        if len(p) > 1:
            top.fill_between(xs, lo, hi, color=colour[method], alpha=0.2)
        else:  # one radius so far: its interval as a bar
            top.errorbar(xs, p["mean"], yerr=p["half"], color=colour[method], capsize=3)
    top.set_ylabel("team return, test worlds")
    legend_beside(top)
    top.grid(alpha=0.3)
    series = list(dict.fromkeys(gained["series"]))
    for i, (name, p) in enumerate(gained.groupby("series", sort=False)):
        method, control = name.split(" - ")
        dodge = 0.08 * (i - (len(series) - 1) / 2)  # side by side at each radius
        bottom.errorbar(p["radius"].map(x) + dodge, p["mean"], yerr=p["half"], marker="o", capsize=3, color=colour.get(method),
                        label=f"{label_of(method)} − {label_of(control)}")
    bottom.axhline(0.0, color="black", lw=0.8)
    bottom.set_ylabel("gain (paired 95 % CI)")
    bottom.set_xticks(range(len(radii)), [radius_text(r) for r in radii])
    bottom.set_xlabel("visibility radius obs_radius_m")
    legend_beside(bottom)
    bottom.grid(alpha=0.3)
    return fig
