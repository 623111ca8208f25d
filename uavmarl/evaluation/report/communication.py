"""Does communication matter? The leader-view probe (:mod:`uavmarl.evaluation.records`) of the
sweep's learning runs, a view of the report's results table rendered by
:func:`uavmarl.evaluation.tables.communication`: the same view as ``scripts/results.py tables``."""
from __future__ import annotations

from uavmarl.evaluation import tables
from uavmarl.evaluation.report.context import Context

TITLE = "## Does communication matter?"


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           "At test time the followers act on the real observations and the leader (the last agent) on a view in "
           "which the other agents' rows are another world's (`shuffled`) or zero (`zeroed`); its own row stays real. "
           "The drops are real minus probed return, paired on the same worlds, one value per seed (mean ± 95 % t-CI "
           "over seeds); a DNN leader (Comp1, `ctde_dnn`) reads only its own row, so its drop is 0 by construction. "
           f"{ctx.episodes} worlds of seed {ctx.seed}.", ""]
    episodes = ctx.records.episodes
    if episodes.empty or not episodes["learns"].any():
        return out + ["No learning run with a readable checkpoint: nothing was probed.", ""]
    return out + tables.communication(episodes[episodes["learns"].astype(bool)])
