"""The paper's orderings of the learning methods, each tested on the sweep's runs
(:mod:`uavmarl.evaluation.claims`): shown, reversed, or not separated at 95 %."""
from __future__ import annotations

from uavmarl.evaluation import claims, paper, views
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.final_results import METRICS
from uavmarl.evaluation.report.format import env_title, label, pm
from uavmarl.evaluation.views import markdown

TITLE = "## The paper's claims, tested"


def lines(ctx: Context) -> list[str]:
    out = [TITLE, "",
           "Each ordering the paper's text states between the learning methods, against the runs above: a run (seed) "
           "is one value (its mean over the evaluation episodes), a method's 95 % Student-t CI is over its runs, and "
           "a claim X > Y is **shown** when X's CI lies wholly above Y's, **reversed** when wholly below, and **not "
           "separated** when they overlap (a claim X ≈ Y: **level** when they overlap); **not tested** with fewer than "
           f"{claims.MIN_RUNS} runs of either. P(X > Y) is the probability of improvement over the pairs of runs.", ""]
    found = claims.verdicts(views.per_run(ctx.records.episodes), paper.CLAIMS) if ctx.records.groups else []
    rows = []
    for v in found:
        c = v.claim
        name, fmt = METRICS.get(c.metric, (c.metric, ".3g"))
        rows.append([env_title(c.env), name, f"{label(c.higher)} {c.relation} {label(c.lower)}",
                     c.source, f"{pm(v.higher, fmt)} ({v.runs[0]})", f"{pm(v.lower, fmt)} ({v.runs[1]})",
                     f"{v.p_higher:.2f}", f"**{v.outcome}**"])
    if rows:
        out += markdown(["env", "metric", "claim", "paper", "X here (runs)", "Y here (runs)", "P(X > Y)", "verdict"], rows)
    else:
        out.append("No claim can be tested: the sweep lacks the two methods of every claim in the same env.")
    return out + [""]
