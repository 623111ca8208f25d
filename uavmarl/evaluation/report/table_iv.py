"""Table IV: UEs served per time step by the agents and by the non-agents, next to the paper's."""
from __future__ import annotations

import math

from uavmarl.evaluation import paper
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import by_env, env_title, figure_lines, label, table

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
    envs = by_env(ctx.evaluation.groups)
    for env, groups in envs:
        with_paper = {g.method for g in groups if env == "pomdp" and g.method in paper.TABLE_IV}
        ts = groups[0].table_iv.t
        header, rows = ["t"], [[str(t)] for t in ts] + [["Total"], ["mean per step, all t"]]
        for g in groups:
            tab = g.table_iv
            header.append(label(g.method))
            for i, row in enumerate(rows[:len(ts)]):  # "—" past a group's shorter episodes
                row.append(cell(tab.agents[i], tab.nonagents[i]) if i < len(tab.agents) else "—")
            rows[-2].append(cell(sum(tab.agents), sum(tab.nonagents)))
            rows[-1].append(cell(tab.total_agents, tab.total_nonagents))
            if g.method in with_paper:
                p = paper.TABLE_IV[g.method]
                header.append(f"{label(g.method)} (paper)")
                for row, t in zip(rows, ts):
                    row.append(paper_cell(g.method, t))
                rows[-2].append(f"{p['sum_agents']} + {p['sum_nonagents']} = {p['sum_total']}" if ts == paper.TABLE_IV_T else "—")
                rows[-1].append("—")
        out += [f"### {env_title(env)}", ""] + table(header, rows) + [""]
    if not envs:
        out += ["No evaluation result (see the notes under Final results).", ""]
    return out + figure_lines(ctx.evaluation.groups, ("served",), ctx.paths)
