"""Per-agent return and QoS: each agent's return per episode and the QoS it serves, beside the
paper's Fig. 4."""
from __future__ import annotations

from uavmarl.evaluation import paper, views
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import by_env, env_title, figure_lines, label, pm, stat
from uavmarl.evaluation.views import markdown

TITLE = "## Per-agent return and QoS"


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           "Each agent's return per episode and the QoS it serves, summed over UEs and steps (the mean over seeds of each run's mean, "
           "± the 95 % t-interval over seeds); agent `b4` (the last) is the Proposed leader. Paper: Fig. 4 (POMDP, "
           "training; the QoS per agent of Fig. 7 has no numbers).", ""]
    groups = by_env(ctx.records.groups)
    agents = views.per_agent(ctx.records.episodes) if groups else None
    for env, methods in groups:
        per_method = {m: agents.loc[(env, m)] for m in methods}  # index: agent
        n = max(len(a) for a in per_method.values())
        header, rows = ["agent"], [[f"b{i + 1}"] for i in range(n)]
        for method, a in per_method.items():
            header += [f"{label(method)} return", f"{label(method)} QoS"]
            for i, row in enumerate(rows):
                row += [pm(stat(a.loc[i], "return"), ".1f"), pm(stat(a.loc[i], "qos"), ".2f")] if i in a.index else ["—", "—"]
            values = paper.PER_AGENT_RETURN.get(method, [])
            if env == "pomdp" and any(values):
                header.append("paper return")
                for i, row in enumerate(rows):
                    row.append((values[i] if n == len(values) else None) or "—")
        out += [f"### {env_title(env)}", ""] + markdown(header, rows) + [""]
    return out + figure_lines(ctx.figures, ("per_agent",), ctx.paths)
