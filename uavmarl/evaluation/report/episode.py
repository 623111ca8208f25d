"""Episode figures: one evaluation episode of the trained policy as maps, altitudes and a GIF."""
from __future__ import annotations

from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import figure_lines

TITLE = "## Episode figures"


def lines(ctx: Context) -> list[str]:
    figs = figure_lines(ctx.figures, ("map", "altitude", "episode_gif"), ctx.paths)
    return [TITLE, "", "One evaluation episode of the trained policy: positions and coverage at t = 0, 5, …, 40 "
            "(paper Fig. 10), altitudes over time (Fig. 11), and an animation.", "",
            *(figs or ["No episode figure (no evaluation result).", ""])]
