"""Greedy evaluation of trained runs: metrics with 95 % CIs, the paper's Table IV (UEs served
per time step), per-agent return and QoS, residual energy against the untrained network,
and the episode figures (paper Section V).

Public interface (used by ``scripts/evaluate.py`` and ``scripts/report.py``):

- :func:`load_trained` ``(path) -> (cfg, method)``: a run directory or checkpoint file
- :func:`untrained_like` ``(cfg) -> method``: the same network as initialised before training
- :func:`greedy_rollout` ``(cfg, method | None, episodes=, seed=) -> TensorDict [episodes, T]``
- :func:`evaluate_runs` ``(run_dirs) -> Evaluation`` (:mod:`uavmarl.evaluation.results`)

Progress (one line per run) goes to the ``logging`` logger ``uavmarl.evaluation.evaluate``
at level INFO.
"""
from __future__ import annotations

import logging
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from uavmarl.envs.config import load_env_config
from uavmarl.evaluation import plots_episode as plots
from uavmarl.evaluation.episodes import energy_curves, episode_record, episode_values, greedy_rollout, served_counts
from uavmarl.evaluation.loading import load_trained, load_trained_checkpoint, untrained_like
from uavmarl.training.checkpoint import run_dir_of
from uavmarl.evaluation.results import EnergyGain, Evaluation, GroupResult, Stat, TableIV

log = logging.getLogger(__name__)

METRICS = ("return", "support_rate", "qos_total", "overlap", "energy_mean", "energy_final", "discharged")
UNKNOWN = "unknown"  # env and method of a run whose config cannot be read
TB_FRAMES_TAG = "eval/episode_frames"


@dataclass
class Rollouts:
    """One policy's evaluation episodes reduced to per-episode tensors (``E`` episodes, ``T`` steps,
    ``M`` agents): ``values`` as :func:`episode_values` (``[E]``, per agent ``[E, M]``), the mean
    battery fraction ``energy [E, T+1]`` and the UEs served ``by_agents``, ``by_nonagents``
    ``[E, T+1]`` and ``per_agent [E, T+1, M]``."""

    values: dict[str, torch.Tensor]
    energy: torch.Tensor
    by_agents: torch.Tensor
    by_nonagents: torch.Tensor
    per_agent: torch.Tensor

    @classmethod
    def of(cls, rollout, n_agents: int) -> Rollouts:
        return cls(episode_values(rollout, n_agents), energy_curves(rollout), *served_counts(rollout, n_agents))


@dataclass
class RunEvaluation:
    """The trained (and, for learning methods, untrained) episodes of one run."""

    cfg: DictConfig
    path: Path
    n_agents: int
    ckpt_episodes: int
    trained: Rollouts
    untrained: Rollouts | None
    record: dict[str, np.ndarray] | None  # the first episode's states, for the maps (first run of a group only)


def evaluate_runs(run_dirs: list[Path], *, episodes: int = 100, seed: int = 12345, device: str = "cpu",
                  out_dir: Path | None = None) -> Evaluation:
    """Evaluate the last checkpoint of each run greedily in ``episodes`` fresh worlds (the same
    worlds, ``UAVBSEnv(cfg.env, num_envs=episodes, seed=seed)``, for every run), grouped by env and
    method (``cfg.env.name``, ``cfg.method.name``).

    A method without learning (``Method.learns`` false: random, spread, planner) acts with its own
    policy (random: uniform actions). Learning methods are also evaluated with
    :func:`untrained_like` (the network before training) in the same worlds, for the residual
    energy comparison. A run whose checkpoint is missing, truncated or corrupt is listed in its
    group's ``skipped`` (group read from its ``config.yaml``, else ``unknown/unknown``) and the
    others are still evaluated. Definitions (fields in :mod:`uavmarl.evaluation.results`):

    - ``metrics`` as :func:`uavmarl.envs.metrics.episode_values` (the training log's ``eval/``
      metrics, per episode: ``return`` summed over agents and steps, means over the steps
      t = 1..T, ``energy_final`` at t = T, ``discharged`` agents at t = T); CI over episodes.
    - ``table_iv``: UEs served by agents (``serving_uav < M``) / by non-agents at the states
      ``t = 0, 5, ...`` up to the shortest ``T`` of the group (t = 0: after reset, before any move).
    - ``per_agent_qos``: QoS of the UEs agent ``m`` serves, summed over UEs and steps.

    With ``out_dir``, each evaluated group's ``figures`` (PNG, see
    :mod:`uavmarl.evaluation.plots_episode`; ``map`` and ``altitude`` of the first episode of the
    first run) and a GIF of that episode, whose frames are also logged with
    ``SummaryWriter.add_images`` under ``eval/episode_frames`` (downsampled 2x, one image grid)
    into ``<run dir>/tb`` at the checkpoint's episode count, where that directory exists.
    """
    result = Evaluation()
    evaluated: dict[str, list[RunEvaluation]] = {}
    for i, path in enumerate(map(Path, run_dirs), start=1):
        tic = time.perf_counter()
        try:
            cfg, method, ckpt = load_trained_checkpoint(path, device=device)
        except (FileNotFoundError, ValueError) as err:
            result.group(*_group_of_unloadable(path)).skipped.append((str(path), str(err)))
            log.info("[%d/%d] %s: skipped: %s", i, len(run_dirs), path, err)
            continue
        group = result.group(str(cfg.env.name), str(cfg.method.name))
        M = load_env_config(cfg.env).n_agents
        others = evaluated.setdefault(group.key, [])
        if others and others[0].n_agents != M:
            reason = f"{M} agents, but the first run of {group.key} has {others[0].n_agents}"
            group.skipped.append((str(path), reason))
            log.info("[%d/%d] %s: skipped: %s", i, len(run_dirs), path, reason)
            continue
        run = _evaluate_one(cfg, method, ckpt, path, M, episodes=episodes, seed=seed, device=device, keep_record=not others)
        others.append(run)
        group.runs.append(str(path))
        group.learns = method.learns
        v = run.trained.values
        log.info("[%d/%d] %s seed %s (%s): return %.1f, support rate %.3f, final energy %.1f %% (%.1f s)",
                 i, len(run_dirs), group.key, cfg.seed, path, float(v["return"].mean()), float(v["support_rate"].mean()),
                 100 * float(v["energy_final"].mean()), time.perf_counter() - tic)
    for group in result.evaluated:
        _summarise(group, evaluated[group.key])
        if out_dir is not None:
            group.figures = _figures(group, evaluated[group.key], Path(out_dir))
    return result


def _evaluate_one(cfg, method, ckpt, path: Path, M: int, *, episodes: int, seed: int, device: str,
                  keep_record: bool) -> RunEvaluation:
    rollout = greedy_rollout(cfg, method, episodes=episodes, seed=seed, device=device)
    untrained = None
    if method.learns:
        untrained = Rollouts.of(greedy_rollout(cfg, untrained_like(cfg, device=device), episodes=episodes, seed=seed,
                                               device=device), M)
    return RunEvaluation(cfg, path, M, int(ckpt.get("episodes", 0)), Rollouts.of(rollout, M), untrained,
                         episode_record(rollout, 0) if keep_record else None)


def _group_of_unloadable(path: Path) -> tuple[str, str]:
    """``(env, method)`` from the run's ``config.yaml`` when it can be read."""
    try:
        cfg = OmegaConf.load((path if path.is_dir() else run_dir_of(path)) / "config.yaml")
        return str(cfg.env.name), str(cfg.method.name)
    except Exception:
        return UNKNOWN, UNKNOWN


def _pooled(runs: list[Rollouts], T: int, name: str) -> torch.Tensor:
    """A ``[E, T'+1, ...]`` field of every run's episodes, cut to the states ``t = 0..T`` and concatenated."""
    return torch.cat([getattr(r, name)[:, : T + 1] for r in runs])


def _summarise(group: GroupResult, runs: list[RunEvaluation]) -> None:
    trained = [r.trained for r in runs]
    T = min(r.energy.shape[1] for r in trained) - 1  # the shortest episode of the group
    values = {name: torch.cat([r.values[name] for r in trained]) for name in trained[0].values}
    agents, nonagents = _pooled(trained, T, "by_agents"), _pooled(trained, T, "by_nonagents")
    times = plots.map_grid_times(T)
    group.metrics = {name: Stat.of(values[name].reshape(-1)) for name in METRICS}
    group.per_run = {name: [float(r.values[name].mean()) for r in trained] for name in METRICS}
    group.table_iv = TableIV(times, [float(agents[:, t].mean()) for t in times], [float(nonagents[:, t].mean()) for t in times],
                             float(agents.mean()), float(nonagents.mean()))
    M = runs[0].n_agents
    group.per_agent_return = [Stat.of(values["return_agent"][:, m]) for m in range(M)]
    group.per_agent_qos = [Stat.of(values["qos_agent"][:, m]) for m in range(M)]
    group.energy_curve = [float(v) for v in _pooled(trained, T, "energy").mean(0)]
    if all(r.untrained is not None for r in runs):
        untrained = [r.untrained for r in runs]
        un = {k: float(torch.cat([r.values[k] for r in untrained]).mean()) for k in ("energy_final", "energy_mean")}
        tr = {k: float(values[k].mean()) for k in un}
        group.energy = EnergyGain(tr["energy_final"], un["energy_final"], energy_gain_pct(tr["energy_final"], un["energy_final"]),
                                  tr["energy_mean"], un["energy_mean"], energy_gain_pct(tr["energy_mean"], un["energy_mean"]))
        group.energy_curve_untrained = [float(v) for v in _pooled(untrained, T, "energy").mean(0)]


def energy_gain_pct(trained: float, untrained: float) -> float | None:
    """``100 (trained / untrained - 1)``: how much more residual energy the trained policy
    keeps, in %; ``None`` when ``untrained`` is 0 (or either is NaN)."""
    if untrained == 0 or math.isnan(trained) or math.isnan(untrained):
        return None
    return 100.0 * (trained / untrained - 1.0)


# ----------------------------------------------------------------------------- figures


def _figures(group: GroupResult, runs: list[RunEvaluation], out_dir: Path) -> dict[str, Path]:
    first = runs[0]
    cfg, M = first.cfg, first.n_agents
    env = load_env_config(cfg.env)
    leader = M - 1 if OmegaConf.select(cfg, "method.actor.actor") == "leader_commnet" else None
    T = len(group.energy_curve) - 1
    trained = [r.trained for r in runs]
    n_ep = sum(r.energy.shape[0] for r in trained)
    stem = out_dir / re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{group.env}_{group.method}")
    name = f"{group.method} ({group.env})"
    where = f"first evaluation episode of {first.path.name}"
    untrained = _pooled([r.untrained for r in runs], T, "energy").numpy() if group.energy is not None else None
    rec = first.record
    gif = Path(f"{stem}_episode.gif")
    frames = plots.animate_episode(rec, env, M, gif, leader=leader, title=f"{name}: {where}")
    _log_frames(first.path if first.path.is_dir() else run_dir_of(first.path), frames, step=first.ckpt_episodes)
    return {
        "served": plots.plot_served(_pooled(trained, T, "per_agent").mean(0).numpy(), _pooled(trained, T, "by_nonagents").mean(0).numpy(),
                                    Path(f"{stem}_served.png"), leader=leader, title=f"{name}: UEs served per time step ({n_ep} episodes)"),
        "energy": plots.plot_energy(
            _pooled(trained, T, "energy").numpy(), untrained, Path(f"{stem}_energy.png"), dt_s=env.dt_s,
            title=f"{name}: agents' residual energy, {len(runs)} run(s) × {n_ep // len(runs)} episodes",
            trained_label="trained (greedy)" if group.learns else "its policy (no learning)"),
        "per_agent": plots.plot_per_agent([(s.mean, s.ci) for s in group.per_agent_return], [(s.mean, s.ci) for s in group.per_agent_qos],
                                          Path(f"{stem}_per_agent.png"), leader=leader,
                                          title=f"{name}: per-agent return and served QoS over {n_ep} episodes"),
        "map": plots.plot_map_grid(rec, env, M, Path(f"{stem}_map.png"), leader=leader, title=f"{name}: UAV-BS positions, {where}"),
        "altitude": plots.plot_altitude(rec, M, Path(f"{stem}_altitude.png"), levels=env.altitude_levels_m, leader=leader,
                                        title=f"{name}: agents' altitude, {where}"),
        "episode_gif": gif,
    }


def _log_frames(run_dir: Path, frames: np.ndarray, *, step: int) -> None:
    """The episode's frames (``uint8 [F, H, W, 3]``, downsampled 2x) into ``<run dir>/tb`` under
    ``eval/episode_frames`` as one ``add_images`` grid; skipped when there is no ``tb/``."""
    tb = run_dir / "tb"
    if not tb.is_dir():
        return
    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(log_dir=str(tb))
    try:
        writer.add_images(TB_FRAMES_TAG, np.ascontiguousarray(frames[:, ::2, ::2]), global_step=step, dataformats="NHWC")
    finally:
        writer.close()


__all__ = ["METRICS", "energy_gain_pct", "evaluate_runs", "greedy_rollout", "load_trained", "untrained_like"]
