"""Per-agent return and QoS: each agent's return per episode and the QoS it serves, beside the
paper's Fig. 4."""
from __future__ import annotations

from uavmarl.evaluation import paper
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import by_env, env_title, figure_lines, label, pm, table

TITLE = "## Per-agent return and QoS"


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           "Each agent's return per episode and the QoS it serves, summed over UEs and steps (mean ± 95 % CI over the "
           "evaluation episodes of all seeds); agent `b4` (the last) is the Proposed leader. Paper: Fig. 4 (POMDP, "
           "training; the QoS per agent of Fig. 7 has no numbers).", ""]
    for env, groups in by_env(ctx.evaluation.groups):
        n = max(len(g.per_agent_return) for g in groups)
        header, rows = ["agent"], [[f"b{i + 1}"] for i in range(n)]
        for g in groups:
            header += [f"{label(g.method)} return", f"{label(g.method)} QoS"]
            for i, row in enumerate(rows):
                row += [pm(g.per_agent_return[i], ".1f"), pm(g.per_agent_qos[i], ".2f")] if i < len(g.per_agent_return) else ["—", "—"]
            values = paper.PER_AGENT_RETURN.get(g.method, [])
            if env == "pomdp" and any(values):
                header.append("paper return")
                for i, row in enumerate(rows):
                    row.append((values[i] if n == len(values) else None) or "—")
        out += [f"### {env_title(env)}", ""] + table(header, rows) + [""]
    return out + figure_lines(ctx.evaluation.groups, ("per_agent",), ctx.paths)
