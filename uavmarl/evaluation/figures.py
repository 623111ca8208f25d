"""The evaluation's figures of each group (paper Section V), drawn from the results table
(:class:`uavmarl.evaluation.records.Records`) by :mod:`uavmarl.evaluation.plots_episode`.

Per group ``<env>_<method>`` in ``out_dir``: ``served``, ``energy`` and ``per_agent`` over the
episodes of all its runs; ``map``, ``altitude`` and the ``episode_gif`` of the first episode of its
first run. Nothing is written into a training run's directory.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from uavmarl.envs.config import load_env_config
from uavmarl.evaluation import plots_episode as plots
from uavmarl.evaluation import views
from uavmarl.evaluation.records import Records

# the figures of a group, in the report's order: kind -> what it shows
FIGURE_KINDS = {
    "served": "UEs served per time step by each agent and by the non-agents (paper Fig. 6)",
    "energy": "agents' residual energy over the episode, trained vs untrained (paper Fig. 9)",
    "per_agent": "each agent's return and served QoS (paper Figs. 4 and 7)",
    "map": "UAV-BS positions and coverage at t = 0, 5, … (paper Fig. 10)",
    "altitude": "agents' altitude over time (paper Fig. 11)",
    "episode_gif": "animation of the same episode (GIF)",
}
Figures = dict[tuple[str, str], dict[str, Path]]  # (env, method) -> kind -> file


def _energy_by_episode(steps: pd.DataFrame, T: int, policy: str) -> np.ndarray | None:
    """``[episodes of all runs, T+1]`` battery fractions of ``policy``; ``None`` when it has no rows."""
    rows = views.select(steps, policy=policy)
    rows = rows[rows["t"] <= T]
    return None if rows.empty else rows.pivot_table(index=["run", "episode"], columns="t", values="energy").to_numpy()


def write_figures(records: Records, out_dir: Path) -> Figures:
    """Every figure of every evaluated group into ``out_dir`` (module docstring)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    served, agents = views.served(records.steps), views.per_agent(records.episodes)
    figures: Figures = {}
    for group in records.groups:
        first = records.first[group]
        env = load_env_config(first.cfg.env)
        M = env.n_agents
        leader = M - 1 if OmegaConf.select(first.cfg, "method.actor.actor") == "leader_commnet" else None
        at = served.loc[group]
        T = int(at.index.max())
        steps = records.steps[(records.steps["env"] == group[0]) & (records.steps["method"] == group[1])]
        runs, n_ep = steps["run"].nunique(), len(views.select(steps)[["run", "episode"]].drop_duplicates())
        learns = bool(steps["learns"].iloc[0])
        stem = out_dir / re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{group[0]}_{group[1]}")
        name, where = f"{group[1]} ({group[0]})", f"first evaluation episode of {first.path.name}"
        gif = Path(f"{stem}_episode.gif")
        plots.animate_episode(first.states, env, M, gif, leader=leader, title=f"{name}: {where}")
        a = agents.loc[group]
        figures[group] = {
            "served": plots.plot_served(at[[f"agent{m}" for m in range(M)]].to_numpy(), at["nonagents"].to_numpy(),
                                        Path(f"{stem}_served.png"), leader=leader,
                                        title=f"{name}: UEs served per time step ({n_ep} episodes)"),
            "energy": plots.plot_energy(
                _energy_by_episode(steps, T, "trained"), _energy_by_episode(steps, T, "untrained"), Path(f"{stem}_energy.png"),
                dt_s=env.dt_s, title=f"{name}: agents' residual energy, {runs} run(s) × {n_ep // runs} episodes",
                trained_label="trained (greedy)" if learns else "its policy (no learning)"),
            "per_agent": plots.plot_per_agent(list(zip(a[("return", "mean")], a[("return", "ci95")])),
                                              list(zip(a[("qos", "mean")], a[("qos", "ci95")])), Path(f"{stem}_per_agent.png"),
                                              leader=leader, title=f"{name}: per-agent return and served QoS over {n_ep} episodes"),
            "map": plots.plot_map_grid(first.states, env, M, Path(f"{stem}_map.png"), leader=leader,
                                       title=f"{name}: UAV-BS positions, {where}"),
            "altitude": plots.plot_altitude(first.states, M, Path(f"{stem}_altitude.png"), levels=env.altitude_levels_m,
                                            leader=leader, title=f"{name}: agents' altitude, {where}"),
            "episode_gif": gif,
        }
    return figures

