"""Table IV: UEs served per time step by the agents and by the non-agents, next to the paper's."""
from __future__ import annotations

import math

from uavmarl.evaluation import paper, views
from uavmarl.evaluation.plots_episode import map_grid_times
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import by_env, env_title, figure_lines, label
from uavmarl.evaluation.views import markdown

TITLE = "## Table IV: UEs served per time step"


def cell(agents: float, nonagents: float) -> str:
    return "—" if math.isnan(agents) or math.isnan(nonagents) else f"{agents:.1f} + {nonagents:.1f} = {agents + nonagents:.1f}"


def paper_cell(method: str, t: int) -> str:
    p = paper.TABLE_IV[method]
    if t not in paper.TABLE_IV_T:
        return "—"
    j = paper.TABLE_IV_T.index(t)
    return f"{p['agents'][j]} + {p['nonagents'][j]} = {p['total'][j]}"


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           "UEs served per time step by the agent UAV-BSs and by the non-agent UAV-BSs in the evaluation episodes "
           "(mean over the evaluation episodes of all seeds), each cell `agents + non-agents = total`; \"Total\" sums "
           "the listed steps, as the paper's last row does; the last row is the mean over every step t = 0..T. "
           "Paper: its Table IV (one inference episode, POMDP, no Random column), shown beside the POMDP results.", ""]
    envs = by_env(ctx.records.groups)
    served = views.served(ctx.records.steps) if envs else None
    for env, methods in envs:
        with_paper = {m for m in methods if env == "pomdp" and m in paper.TABLE_IV}
        counts = {m: served.loc[(env, m)] for m in methods}  # index t = 0..T
        ts = map_grid_times(int(counts[methods[0]].index.max()))
        header, rows = ["t"], [[str(t)] for t in ts] + [["Total"], ["mean per step, all t"]]
        for method in methods:
            at = counts[method]
            listed = at.loc[[t for t in ts if t in at.index]]
            header.append(label(method))
            for t, row in zip(ts, rows):  # "—" past a group's shorter episodes
                row.append(cell(at.at[t, "agents"], at.at[t, "nonagents"]) if t in at.index else "—")
            rows[-2].append(cell(listed["agents"].sum(), listed["nonagents"].sum()))
            rows[-1].append(cell(at["agents"].mean(), at["nonagents"].mean()))
            if method in with_paper:
                p = paper.TABLE_IV[method]
                header.append(f"{label(method)} (paper)")
                for row, t in zip(rows, ts):
                    row.append(paper_cell(method, t))
                rows[-2].append(f"{p['sum_agents']} + {p['sum_nonagents']} = {p['sum_total']}" if ts == paper.TABLE_IV_T else "—")
                rows[-1].append("—")
        out += [f"### {env_title(env)}", ""] + markdown(header, rows) + [""]
    if not envs:
        out += ["No evaluation result (see the notes under Final results).", ""]
    return out + figure_lines(ctx.figures, ("served",), ctx.paths)
