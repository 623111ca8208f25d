"""Every value of the paper's Section V that the evaluation report compares against.

Transcribed by hand from the source paper (Section V, "Performance Evaluation");
each constant cites its figure or table. Figure numbers count the paper's figure environments in
order (Fig. 3 = total reward, Fig. 4 = each agent's reward, Fig. 5 = support rate and total QoS,
Fig. 6 = UEs served, Fig. 7 = each agent's QoS, Fig. 8 = overlapping rate, Fig. 9 = residual
energy, Figs. 10-11 = positions and altitudes); tables likewise (Table IV = UEs served per time
step, Table V = computational cost). The figures themselves are not in paper.tex, only the text's
readings of them, so those values are approximate ("about 1,000") and are kept as the text
gives them. ``None`` means the paper gives no number. ``CLAIMS`` are the orderings its text states
between the learning methods, tested by ``uavmarl.evaluation.claims``.
"""
from __future__ import annotations

from dataclasses import dataclass

# Fig. 4 (each agent's reward, POMDP): "the reward value of b4 is commonly the highest, from about
# 400 to 450" (all but Random); Proposed's three DNN agents "get even reward at around 200"; in
# Comp1 and Comp2 "the reward of b1 and b2 follows the next at around 200. However, b3 has a lower
# reward than b1 and b2". b_{m+1} is our agent m; b4 (agent 3) is the Proposed leader.
PER_AGENT_RETURN = {
    "proposed": ["≈ 200", "≈ 200", "≈ 200", "≈ 400–450"],
    "comp1": ["≈ 200", "≈ 200", "< 200", "≈ 400–450"],
    "comp2": ["≈ 200", "≈ 200", "< 200", "≈ 400–450"],
    "random": [None, None, None, None],
}

# Table IV: UEs served by UAV-BSs at each time step of one inference episode (POMDP, 25 UEs).
# Columns per method: Total, Agents, Non-agents; last row the sums over the nine steps
# (they add up). The paper has no Random column.
TABLE_IV_T = [0, 5, 10, 15, 20, 25, 30, 35, 40]
TABLE_IV = {
    "proposed": {
        "total":     [18, 21, 23, 23, 22, 22, 20, 21, 22],
        "agents":    [10, 15, 16, 16, 17, 15, 20, 21, 22],
        "nonagents": [8, 6, 7, 7, 5, 7, 0, 0, 0],
        "sum_total": 192, "sum_agents": 152, "sum_nonagents": 40,
    },
    "comp1": {
        "total":     [18, 22, 22, 22, 22, 18, 20, 19, 20],
        "agents":    [10, 17, 17, 17, 17, 17, 18, 19, 20],
        "nonagents": [8, 5, 5, 5, 5, 1, 2, 0, 0],
        "sum_total": 183, "sum_agents": 152, "sum_nonagents": 31,
    },
    "comp2": {
        "total":     [18, 20, 21, 19, 18, 21, 19, 20, 18],
        "agents":    [10, 13, 18, 16, 15, 18, 16, 17, 18],
        "nonagents": [8, 7, 3, 3, 3, 3, 3, 3, 0],
        "sum_total": 174, "sum_agents": 141, "sum_nonagents": 33,
    },
}

# Fig. 9 and "Energy Consumption" (Proposed, inference): trained agents end the episode with
# "231.6 % higher residual energy" than untrained (initial-policy) agents, and keep "a 25.02 %
# higher average residual energy across the entire episode".
ENERGY_GAIN_FINAL_PCT = 231.6
ENERGY_GAIN_MEAN_PCT = 25.02

# Table V: computational cost in FLOPs per forward pass (the paper writes "FLOPS").
TABLE_V_FLOPS = {"DNN": 38_457, "CommNet": 422_201, "Proposed": 537_572, "Comp1": 153_828, "Comp2": 1_688_804}


@dataclass(frozen=True)
class Claim:
    """One comparison the paper's text states between two learning methods: ``higher`` above
    ``lower`` (``relation`` ">") or the two level (``relation`` "≈") in ``metric`` (a key of the
    evaluation's per-run values) in ``env``; ``source`` quotes where the paper says it."""

    metric: str
    env: str
    higher: str
    lower: str
    relation: str
    source: str


# Section V-B. Fig. 3(a) (POMDP): Proposed ≈ 1,000 > Comp1 ≈ 900 > Comp2 ≈ 800; Fig. 3(b) (FOMDP):
# every method "converges from 900 to 950"; Fig. 5(a) (POMDP): Proposed ≈ 0.9, Comp1 and Comp2 ≈ 0.8.
CLAIMS = (
    Claim("return", "pomdp", "proposed", "comp1", ">", "Fig. 3(a): Proposed ≈ 1,000, Comp1 ≈ 900"),
    Claim("return", "pomdp", "proposed", "comp2", ">", "Fig. 3(a): Proposed ≈ 1,000, Comp2 ≈ 800"),
    Claim("return", "pomdp", "comp1", "comp2", ">", "Fig. 3(a): Comp1 ≈ 900, Comp2 ≈ 800"),
    Claim("support_rate", "pomdp", "proposed", "comp1", ">", "Fig. 5(a): Proposed ≈ 0.9, Comp1 ≈ 0.8"),
    Claim("support_rate", "pomdp", "proposed", "comp2", ">", "Fig. 5(a): Proposed ≈ 0.9, Comp2 ≈ 0.8"),
    Claim("return", "fomdp", "proposed", "comp1", "≈", "Fig. 3(b): every method 900–950"),
    Claim("return", "fomdp", "proposed", "comp2", "≈", "Fig. 3(b): every method 900–950"),
    Claim("return", "fomdp", "comp1", "comp2", "≈", "Fig. 3(b): every method 900–950"),
)
