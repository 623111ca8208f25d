"""Residual energy: the agents' battery with the trained policy and with the same network before
training, against the paper's +231.6 % (end) and +25.02 % (mean over the episode)."""
from __future__ import annotations

import math

from uavmarl.evaluation import paper, views
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import by_env, figure_lines, label, num, pct
from uavmarl.evaluation.views import markdown

TITLE = "## Residual energy: trained vs untrained"
PAPER_GAINS = f"+{paper.ENERGY_GAIN_FINAL_PCT} % / +{paper.ENERGY_GAIN_MEAN_PCT} %"


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           "Agents' residual battery fraction with the trained policy and with the same network before training "
           "(untrained), in the same evaluation worlds; gain = trained / untrained − 1; — for a method without "
           f"learning. Paper (Proposed, Fig. 9): **+{paper.ENERGY_GAIN_FINAL_PCT} %** at the end of the episode, "
           f"**+{paper.ENERGY_GAIN_MEAN_PCT} %** on average over the episode.", ""]
    rows, groups = [], by_env(ctx.records.groups)
    gains = views.energy(ctx.records.episodes) if groups else None
    for env, methods in groups:
        for method in methods:
            e = gains.loc[(env, method)]
            cells = ["—"] * 6 if math.isnan(e["untrained_final"]) else [
                num(e["trained_final"], ".3f"), num(e["untrained_final"], ".3f"), pct(e["gain_final_pct"]),
                num(e["trained_mean"], ".3f"), num(e["untrained_mean"], ".3f"), pct(e["gain_mean_pct"])]
            rows.append([env, label(method), *cells, PAPER_GAINS if method == "proposed" else "—"])
    out += markdown(["env", "method", "trained, end", "untrained, end", "gain, end", "trained, mean", "untrained, mean",
                     "gain, mean", "paper gain end / mean"], rows) if rows else ["No evaluation result."]
    return out + [""] + figure_lines(ctx.figures, ("energy",), ctx.paths)
