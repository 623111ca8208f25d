"""The figures of a results folder's groups (paper Section V), drawn from its tables by
:mod:`uavmarl.evaluation.plots_episode`, and the maps of one episode of a run.

Per group ``<env>_<method>`` in ``out_dir`` (:func:`group_figures`): ``served``, ``energy`` and
``per_agent``, over the runs, from ``episodes.csv`` and ``steps.csv`` as ``collect`` wrote them.
:func:`episode_figures` plays one world of a run's last checkpoint for the map grid, the altitude
and the animation: a picture of a policy, no statistic. Nothing is written into a training run's
directory.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from uavmarl.envs.config import load_env_config
from uavmarl.envs.metrics import episode_record
from uavmarl.envs.rollout import TEST_SEED
from uavmarl.evaluation import plots_episode as plots
from uavmarl.evaluation import views
from uavmarl.evaluation.records import play
from uavmarl.training.factory import load_trained

# the figures of a group, in the report's order: kind -> what it shows
FIGURE_KINDS = {
    "served": "UEs served per time step by each agent and by the non-agents (paper Fig. 6)",
    "energy": "agents' residual energy over the episode, trained vs untrained (paper Fig. 9)",
    "per_agent": "each agent's return and served QoS (paper Figs. 4 and 7)",
}
EPISODE_KINDS = {
    "map": "UAV-BS positions and coverage at t = 0, 5, … (paper Fig. 10)",
    "altitude": "agents' altitude over time (paper Fig. 11)",
    "episode_gif": "animation of the same episode (GIF)",
}
Figures = dict[tuple[str, str], dict[str, Path]]  # (env, method) -> kind -> file


def _stem(out_dir: Path, *names: str) -> str:
    return str(out_dir / re.sub(r"[^A-Za-z0-9_.-]+", "_", "_".join(names)))


def _energy_by_run(steps: pd.DataFrame, T: int, policy: str) -> np.ndarray | None:
    """``[runs, T+1]`` battery fractions of ``policy``; ``None`` when it has no rows."""
    rows = views.select(steps, policy=policy)
    rows = rows[rows["t"] <= T]
    return None if rows.empty else rows.pivot_table(index="run", columns="t", values="energy").to_numpy()


def group_figures(episodes: pd.DataFrame, steps: pd.DataFrame, out_dir: Path) -> Figures:
    """Every figure of :data:`FIGURE_KINDS` of every group of ``episodes`` into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    served, agents, figures = views.served(steps), views.per_agent(episodes), {}
    for group, ep in episodes.groupby(views.GROUP, sort=False):
        M = len(views.agent_columns(ep))
        leader = M - 1 if ep["actor"].iloc[0] == "leader_commnet" else None
        st = steps[(steps["env"] == group[0]) & (steps["method"] == group[1])]
        at, a, runs = served.loc[group], agents.loc[group], ep["run"].nunique()
        stem, name = _stem(out_dir, *group), f"{group[1]} ({group[0]}), {runs} run(s)"
        figures[group] = {
            "served": plots.plot_served(at[[f"agent{m}" for m in range(M)]].to_numpy(), at["nonagents"].to_numpy(),
                                        Path(f"{stem}_served.png"), leader=leader, title=f"{name}: UEs served per time step"),
            "energy": plots.plot_energy(
                _energy_by_run(st, int(at.index.max()), "trained"), _energy_by_run(st, int(at.index.max()), "untrained"),
                Path(f"{stem}_energy.png"), title=f"{name}: agents' residual energy",
                trained_label="trained (greedy)" if bool(ep["learns"].iloc[0]) else "its policy (no learning)"),
            "per_agent": plots.plot_per_agent(list(zip(a[("return", "mean")], a[("return", "ci95")])),
                                              list(zip(a[("qos", "mean")], a[("qos", "ci95")])), Path(f"{stem}_per_agent.png"),
                                              leader=leader, title=f"{name}: per-agent return and served QoS"),
        }
    return figures


def episode_figures(run_dir: Path, out_dir: Path, *, seed: int = TEST_SEED, device: str = "cpu") -> dict[str, Path]:
    """The :data:`EPISODE_KINDS` of the first of the worlds of ``seed`` (the test worlds by default),
    played greedily by the last checkpoint of ``run_dir``, into ``out_dir``."""
    cfg, method, _ = load_trained(run_dir, device=device)
    env = load_env_config(cfg.env)
    rollout, _ = play(cfg, method, episodes=2, seed=seed, device=device)
    rec = episode_record(rollout, 0)
    M, leader = env.n_agents, env.n_agents - 1 if cfg.method.get("actor", {}).get("actor") == "leader_commnet" else None
    stem = _stem(out_dir, str(cfg.env.name), str(cfg.method.name), f"seed{cfg.seed}")
    where = f"{cfg.method.name} ({cfg.env.name}) seed {cfg.seed}, world 0 of seed {seed}"
    out_dir.mkdir(parents=True, exist_ok=True)
    gif = Path(f"{stem}_episode.gif")
    plots.animate_episode(rec, env, M, gif, leader=leader, title=where)
    return {"map": plots.plot_map_grid(rec, env, M, Path(f"{stem}_map.png"), leader=leader, title=f"UAV-BS positions, {where}"),
            "altitude": plots.plot_altitude(rec, M, Path(f"{stem}_altitude.png"), levels=env.altitude_levels_m,
                                            leader=leader, title=f"Agents' altitude, {where}"),
            "episode_gif": gif}
