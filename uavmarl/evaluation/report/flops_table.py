"""Computational cost: the actors' forward FLOPs and parameters, counted by the FLOP counter
(:func:`uavmarl.evaluation.flops.measure`, the table ``scripts/bench.py flops`` prints), beside the
paper's Table V."""
from __future__ import annotations

from uavmarl.evaluation.flops import format_table, measure
from uavmarl.evaluation.report.context import Context

TITLE = "## Computational cost (Table V)"


def lines(ctx: Context) -> list[str]:
    report = measure()  # the default world's sizes, as the paper's Table V
    return [TITLE, "", f"Forward FLOPs per batch element and parameters of the actors at M = {report.n_agents}, "
            f"K = {report.n_nonagents}, N = {report.n_ues} (observation {report.obs_dim}), counted with torch's "
            "FlopCounterMode (`uavmarl.evaluation.flops`; `python scripts/bench.py flops` prints the same table, and "
            "docs/flops.md explains it), with the paper's Table V:", "", format_table(report), ""]
