"""The paper's orderings of the learning methods, each tested on the sweep's runs
(:mod:`uavmarl.evaluation.claims`): on the difference's Welch 95 % interval."""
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
           "is one value (its mean over the evaluation episodes), and a claim is judged on the difference X − Y with "
           "its 95 % Welch interval over the runs: X > Y is **shown** when the interval lies above 0, **reversed** when "
           "below, and **not separated** otherwise; X ≈ Y is **level** only when the whole interval lies within the "
           f"equivalence bound (± {claims.EQUIVALENCE['return']:.0f} in return), **not level** when it excludes 0; "
           f"**not tested** with fewer than {claims.MIN_RUNS} runs of either. P(X > Y) is the probability of "
           "improvement over the pairs of runs.", ""]
    found = claims.verdicts(views.per_run(ctx.records.episodes), paper.CLAIMS) if ctx.records.groups else []
    rows = []
    for v in found:
        c = v.claim
        name, fmt = METRICS.get(c.metric, (c.metric, ".3g"))
        rows.append([env_title(c.env), name, f"{label(c.higher)} {c.relation} {label(c.lower)}",
                     c.source, f"{pm(v.higher, fmt)} ({v.runs[0]})", f"{pm(v.lower, fmt)} ({v.runs[1]})",
                     pm(v.diff, fmt), f"{v.p_higher:.2f}", f"**{v.outcome}**"])
    if rows:
        out += markdown(["env", "metric", "claim", "paper", "X here (runs)", "Y here (runs)", "X − Y (Welch 95 %)", "P(X > Y)",
                             "verdict"], rows)
    else:
        out.append("No claim can be tested: the sweep lacks the two methods of every claim in the same env.")
    return out + [""]
