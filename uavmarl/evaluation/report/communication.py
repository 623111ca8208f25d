"""Does communication matter? The leader-view probe (:mod:`uavmarl.evaluation.records`) on the sweep's
learning runs, in the report's worlds, rendered by :func:`uavmarl.evaluation.tables.communication`:
the same view of the same results table as ``scripts/results.py tables``."""
from __future__ import annotations

import pandas as pd

from uavmarl.evaluation import tables
from uavmarl.evaluation.records import run_records
from uavmarl.evaluation.report.context import Context

TITLE = "## Does communication matter?"


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           "At test time the followers act on the real observations and the leader (the last agent) on a view in "
           "which the other agents' rows are another world's (`shuffled`) or zero (`zeroed`); its own row stays real. "
           "The drops are real minus probed return, paired on the same worlds, one value per seed (mean ± 95 % t-CI "
           "over seeds); a DNN leader (Comp1, `ctde_dnn`) reads only its own row, so its drop is 0 by construction. "
           f"{ctx.episodes} worlds of seed {ctx.seed}.", ""]
    runs = [r.path for groups in ctx.by_group.values() for rs in groups.values() for r in rs if r.learns]
    frames = []
    for path in runs:
        try:
            frames.append(run_records(path, episodes=max(ctx.episodes, 2), seed=ctx.seed).assign(run=str(path)))
        except Exception as err:  # no, a broken or a foreign checkpoint: named, the rest probed
            err = f"{type(err).__name__}: {err}"
            out.append(f"- {path}: not probed ({err})")
    if not frames:
        return out + ["No learning run with a readable checkpoint: nothing was probed.", ""]
    return out + tables.communication(pd.concat(frames, ignore_index=True))
