"""Final results: the greedy evaluation of each run's final checkpoint, methods side by side with
95 % CIs and the paper's values; and the runs' own last greedy evaluation from ``metrics.csv``."""
from __future__ import annotations

from uavmarl.evaluation import paper, views
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import by_env, env_title, label, pm, stat
from uavmarl.evaluation.runs import Stat
from uavmarl.evaluation.views import markdown

TITLE = "## Final results"
METRICS = {  # metric -> (label, format)
    "return": ("return per episode", ".1f"),
    "support_rate": ("support rate τ", ".3f"),
    "qos_total": ("total QoS per step", ".2f"),
    "overlap": ("overlap ω", ".3f"),
    "energy_mean": ("residual energy, episode mean (battery fraction)", ".3f"),
    "energy_final": ("residual energy at the end (battery fraction)", ".3f"),
    "discharged": ("agents discharged at the end", ".2f"),
}
LOGGED = ("return", "support_rate", "qos_total", "overlap", "energy_final")
PAPER = {"return": paper.RETURN, "support_rate": paper.SUPPORT_RATE, "qos_total": paper.QOS_TOTAL, "overlap": paper.OVERLAP}


def lines(ctx: Context) -> list[str]:
    return evaluated(ctx) + logged(ctx)


def evaluated(ctx: Context) -> list[str]:
    """The greedy evaluation's metrics per group, beside the paper's."""
    out = [TITLE, "",
           f"Greedy evaluation of each run's final checkpoint in {ctx.episodes} fresh episodes (evaluation seed "
           f"{ctx.seed}, the same worlds for every run and method): the mean over seeds of each run's mean, ± the 95 % "
           "t-interval over seeds (`uavmarl.evaluation.views.over_seeds`; a mean alone with one seed). \"paper\": the values the paper's Section V "
           "reads off its figures (training-phase curves, POMDP unless stated; `uavmarl/evaluation/paper.py`), beside "
           "the methods the paper has; — where it gives none.", ""]
    out += [f"- {n}" for n in ctx.eval_notes] + ([""] if ctx.eval_notes else [])
    groups = by_env(ctx.records.groups)
    stats = views.over_seeds(ctx.records.episodes, METRICS) if groups else None
    for env, methods in groups:
        header, rows = ["metric"], [[name] for name, _ in METRICS.values()]
        for method in methods:
            header.append(label(method))
            for row, (metric, (_, fmt)) in zip(rows, METRICS.items()):
                row.append(pm(stat(stats.loc[(env, method)], metric), fmt))
            if method in paper.RETURN.get(env, {}):  # a method the paper has
                header.append("paper")
                for row, metric in zip(rows, METRICS):
                    row.append(PAPER.get(metric, {}).get(env, {}).get(method) or "—")
        out += [f"### {env_title(env)}", ""] + markdown(header, rows) + [""]
    return out


def logged(ctx: Context) -> list[str]:
    """The runs' own last greedy evaluation, from ``metrics.csv``."""
    out = ["### Last greedy evaluation logged during training", "",
           "From `metrics.csv`: the last `eval/` values of each run (`trainer.eval_envs` worlds) and, for learning "
           "methods, the untrained policy's (step 0), mean ± 95 % CI over seeds.", ""]
    for env, methods in ctx.by_group.items():
        header, rows = ["metric"], [[METRICS[metric][0]] for metric in LOGGED]
        for m, rs in methods.items():
            header.append(f"{label(m)} end")
            for row, metric in zip(rows, LOGGED):
                row.append(pm(Stat.of([r.last(f"eval/{metric}") for r in rs]), METRICS[metric][1]))
            if all(r.learns for r in rs):
                header.append(f"{label(m)} untrained")
                for row, metric in zip(rows, LOGGED):
                    row.append(pm(Stat.of([r.at(f"eval/{metric}", 0) for r in rs]), METRICS[metric][1]))
        out += [f"**{env_title(env)}**", ""] + markdown(header, rows) + [""]
    return out
