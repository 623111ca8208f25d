"""Learning curves: each run's ``metrics.csv`` as mean and 95 % CI over seeds (uavmarl/evaluation/curves.py)."""
from __future__ import annotations

from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import env_title, image

TITLE = "## Learning curves"
INTRO = ("From each run's `metrics.csv`: mean over seeds (line) and 95 % Student-t confidence band, at the steps all "
         "seeds logged; a method without learning (random, the reference policies) is a dashed line at its mean "
         "over seeds and steps. Left panels: greedy evaluation in `trainer.eval_envs` fresh worlds every "
         "`trainer.eval_every` iterations (step 0 = the untrained policy); right panels: the training episodes "
         "themselves, with exploration. \"Averaged per 10 % of training\": each run's training episodes averaged "
         "within ten equal slices of its `trainer.episodes`, then mean ± 95 % CI over seeds (the paper's Fig. 8(b) "
         "uses slices of 10k of 50k epochs).")
FIGURES = {
    "return": "Total return (paper Fig. 3)",
    "return_per_agent_eval": "Each agent's return, greedy evaluation (paper Fig. 4)",
    "return_per_agent_train": "Each agent's return, training episodes (paper Fig. 4)",
    "support_rate": "Support rate (paper Fig. 5(a))",
    "qos_total": "Total QoS (paper Fig. 5(b))",
    "overlap": "Overlap ratio ω (paper Fig. 8(a))",
    "binned_return": "Return, averaged per 10 % of training",
    "binned_support_rate": "Support rate, averaged per 10 % of training",
    "binned_qos_total": "Total QoS, averaged per 10 % of training",
    "binned_overlap": "Overlap ω, averaged per 10 % of training (paper Fig. 8(b))",
}


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "", INTRO, ""]
    for env, figs in ctx.curve_figures.items():
        out += [f"### {env_title(env)}", ""]
        for kind, title in FIGURES.items():
            if kind in figs and figs[kind].is_file():
                out += image(figs[kind], f"{env}: {title}", title, ctx.paths)
    if not ctx.curve_figures:
        out += ["No learning curve: no run has readable metrics.", ""]
    if ctx.curve_notes:
        out += ["Notes:", ""] + [f"- {ctx.paths.short(n)}" for n in dict.fromkeys(ctx.curve_notes)] + [""]
    return out
