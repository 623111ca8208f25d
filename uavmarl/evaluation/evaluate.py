"""Greedy evaluation of trained runs: metrics with 95 % CIs, the paper's Table IV (UEs served
per time step), per-agent return and QoS, residual energy against the untrained network,
and the episode figures (paper Section V).

Public interface (used by ``scripts/evaluate.py`` and ``scripts/report.py``):

- :func:`load_trained` ``(path) -> (cfg, method)``: a run directory or checkpoint file
- :func:`untrained_like` ``(cfg) -> method``: the same network as initialised before training
- :func:`greedy_rollout` ``(cfg, method | None, episodes=, seed=) -> TensorDict [episodes, T]``
- :func:`evaluate_runs` ``(run_dirs) -> dict`` (layout in its docstring)

Progress (one line per run) goes to the ``logging`` logger ``uavmarl.evaluation.evaluate``
at level INFO.
"""
from __future__ import annotations

import logging
import math
import re
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from omegaconf import OmegaConf

from uavmarl.envs.config import load_env_config
from uavmarl.evaluation import plots_episode as plots
from uavmarl.evaluation.episodes import energy_curves, episode_record, episode_values, greedy_rollout, served_counts
from uavmarl.evaluation.loading import load_trained, load_trained_checkpoint, run_dir_of, untrained_like
from uavmarl.evaluation.runs import mean_ci95

log = logging.getLogger(__name__)

METRICS = ("return", "support_rate", "qos_total", "overlap", "energy_mean", "energy_final", "discharged")
PAPER_ENERGY_GAIN_PCT = {"final": 231.6, "mean": 25.02}  # paper Section V-B: trained vs initial policy
UNKNOWN_GROUP = "unknown/unknown"
TB_FRAMES_TAG = "eval/episode_frames"


def evaluate_runs(run_dirs: list[Path], *, episodes: int = 100, seed: int = 12345, device: str = "cpu",
                  out_dir: Path | None = None) -> dict:
    """Evaluate the last checkpoint of each run greedily in ``episodes`` fresh worlds (the same
    worlds, ``UAVBSEnv(cfg.env, num_envs=episodes, seed=seed)``, for every run), grouped by
    ``"<env>/<method>"`` (``cfg.env.name``/``cfg.method.name``).

    Random-method runs act uniformly at random. Learning methods are also evaluated with
    :func:`untrained_like` (the network before training) in the same worlds, for the residual
    energy comparison. A run whose checkpoint is missing, truncated or corrupt is listed under
    its group's ``"skipped"`` (group read from its ``config.yaml``, else ``"unknown/unknown"``)
    and the others are still evaluated.

    Returns::

        {"groups": {"<env>/<method>": {
            "env": str, "method": str,
            "runs": [str],                    # evaluated run paths, as given
            "skipped": [(str, str)],          # (path, reason)
            "metrics": {name: (mean, ci95)},  # METRICS; per-episode values of all runs pooled
            "per_run": {name: [float]},       # METRICS; each evaluated run's mean over its episodes
            "table_iv": {"t": [0, 5, ...], "agents": [...], "nonagents": [...],
                         "total_agents": float, "total_nonagents": float},
            "per_agent": {"return": [(mean, ci95)] * M, "qos": [(mean, ci95)] * M},
            "energy": {"trained_final", "untrained_final", "gain_final_pct",
                       "trained_mean", "untrained_mean", "gain_mean_pct"} | None,
            "energy_curve": {"trained": [T+1 floats], "untrained": [T+1 floats] | None}}},
         "figures": {name: Path}}

    Definitions: ``metrics`` as :func:`uavmarl.training.metrics.episode_values` (the training
    log's ``eval/`` metrics, per episode: ``return`` summed over agents and steps, means over the
    steps t = 1..T, ``energy_final`` at t = T, ``discharged`` agents at t = T); CI = half-width of
    the 95 % Student-t interval over episodes. ``table_iv``: mean over episodes of the UEs served
    by agents (``serving_uav < M``) / by non-agents at the states ``t = 0, 5, ...`` up to the
    shortest ``T`` of the group (t = 0: after reset, before any move); ``total_*``: mean over
    episodes and all states ``t = 0..T`` (the paper's "Total" row is the sum of the listed rows).
    ``per_agent.qos``: QoS of the UEs agent ``m`` serves, summed over UEs and steps.
    ``energy``: agents' mean residual battery fraction at ``t = T`` (``*_final``) and averaged
    over ``t = 1..T`` (``*_mean``), trained vs untrained; ``gain_*_pct = 100 (trained /
    untrained - 1)`` (``None`` when untrained is 0); the whole entry is ``None`` for random.
    ``energy_curve``: mean battery fraction at ``t = 0..T``. A group with no evaluated run has
    ``"runs": []`` and ``None`` (``{}`` for ``metrics``) for the rest.

    With ``out_dir``, PNG figures per group (see :mod:`uavmarl.evaluation.plots_episode`):
    ``<key>/energy``, ``/map`` (t = 0, 5, ... of the first episode of the first run),
    ``/altitude`` (same episode), ``/per_agent``, ``/served`` and ``/episode_gif`` (a GIF of that
    episode, whose frames are also logged with ``SummaryWriter.add_images`` under
    ``eval/episode_frames`` — downsampled 2x, one image grid — into ``<run dir>/tb`` at the
    checkpoint's episode count, where that directory exists).
    """
    run_dirs = [Path(p) for p in run_dirs]
    groups: dict[str, dict] = {}
    evaluated: dict[str, list[dict]] = {}
    for i, path in enumerate(run_dirs, start=1):
        tic = time.perf_counter()
        try:
            cfg, method, ckpt = load_trained_checkpoint(path, device=device)
        except (FileNotFoundError, ValueError) as err:
            key = _group_of_unloadable(path)
            _group(groups, key)["skipped"].append((str(path), str(err)))
            log.info("[%d/%d] %s: skipped: %s", i, len(run_dirs), path, err)
            continue
        key = f"{cfg.env.name}/{cfg.method.name}"
        group = _group(groups, key)
        M = load_env_config(cfg.env).n_agents
        others = evaluated.setdefault(key, [])
        if others and others[0]["M"] != M:
            reason = f"{M} agents, but the first run of {key} has {others[0]['M']}"
            group["skipped"].append((str(path), reason))
            log.info("[%d/%d] %s: skipped: %s", i, len(run_dirs), path, reason)
            continue
        result = _evaluate_one(cfg, method, ckpt, path, M, episodes=episodes, seed=seed, device=device,
                               keep_record=not others)
        others.append(result)
        group["runs"].append(str(path))
        log.info("[%d/%d] %s seed %s (%s): return %.1f, support rate %.3f, final energy %.1f %% (%.1f s)",
                 i, len(run_dirs), key, cfg.seed, path, float(result["values"]["return"].mean()),
                 float(result["values"]["support_rate"].mean()), 100 * float(result["values"]["energy_final"].mean()),
                 time.perf_counter() - tic)
    for key, group in groups.items():
        if evaluated.get(key):
            group.update(_summarise(evaluated[key]))
    figures: dict[str, Path] = {}
    if out_dir is not None:
        for key, group in groups.items():
            if evaluated.get(key):
                figures.update(_figures(key, group, evaluated[key], Path(out_dir)))
    return {"groups": groups, "figures": figures}


# ----------------------------------------------------------------------------- one run


def _evaluate_one(cfg, method, ckpt, path: Path, M: int, *, episodes: int, seed: int, device: str, keep_record: bool) -> dict:
    """The trained (and, for learning methods, untrained) rollouts of one run, reduced to
    per-episode values; the full rollout is not kept."""
    out: dict[str, Any] = {"cfg": cfg, "M": M, "path": path, "ckpt_episodes": int(ckpt.get("episodes", 0))}
    rollout = greedy_rollout(cfg, method, episodes=episodes, seed=seed, device=device)
    out.update(_reduce(rollout, M))
    if keep_record:
        out["record"] = episode_record(rollout, 0)
    out["untrained"] = None  # random: no network to compare with
    if method.eval_policy is not None:
        untrained = greedy_rollout(cfg, untrained_like(cfg, device=device), episodes=episodes, seed=seed, device=device)
        out["untrained"] = _reduce(untrained, M)
    return out


def _reduce(rollout, M: int) -> dict[str, Any]:
    agents, nonagents, per_agent = served_counts(rollout, M)
    return {"values": episode_values(rollout, M), "energy_curve": energy_curves(rollout),
            "served_agents": agents, "served_nonagents": nonagents, "served_per_agent": per_agent}


def _group(groups: dict, key: str) -> dict:
    if key not in groups:
        env, _, method = key.partition("/")
        groups[key] = {"env": env, "method": method, "runs": [], "skipped": [], "metrics": {}, "per_run": {}, "table_iv": None,
                       "per_agent": None, "energy": None, "energy_curve": None}
    return groups[key]


def _group_of_unloadable(path: Path) -> str:
    """``"<env>/<method>"`` from the run's ``config.yaml`` when it can be read."""
    candidates = [path / "config.yaml"] if path.is_dir() else [run_dir_of(path) / "config.yaml"]
    for file in candidates:
        try:
            cfg = OmegaConf.load(file)
            return f"{cfg.env.name}/{cfg.method.name}"
        except Exception:
            continue
    return UNKNOWN_GROUP


# ----------------------------------------------------------------------------- summaries


def _ci(x: torch.Tensor) -> tuple[float, float]:
    return mean_ci95([float(v) for v in x.reshape(-1)])


def _summarise(runs: list[dict]) -> dict:
    M = runs[0]["M"]
    T = min(r["energy_curve"].shape[1] for r in runs) - 1  # the shortest episode of the group
    values = {name: torch.cat([r["values"][name] for r in runs]) for name in runs[0]["values"]}
    agents = torch.cat([r["served_agents"][:, : T + 1] for r in runs])
    nonagents = torch.cat([r["served_nonagents"][:, : T + 1] for r in runs])
    times = plots.map_grid_times(T)
    curve = torch.cat([r["energy_curve"][:, : T + 1] for r in runs])
    out = {
        "metrics": {name: _ci(values[name]) for name in METRICS},
        "per_run": {name: [float(r["values"][name].mean()) for r in runs] for name in METRICS},
        "table_iv": {"t": times, "agents": [float(agents[:, t].mean()) for t in times],
                     "nonagents": [float(nonagents[:, t].mean()) for t in times],
                     "total_agents": float(agents.mean()), "total_nonagents": float(nonagents.mean())},
        "per_agent": {"return": [_ci(values["return_agent"][:, m]) for m in range(M)],
                      "qos": [_ci(values["qos_agent"][:, m]) for m in range(M)]},
        "energy": None,
        "energy_curve": {"trained": [float(v) for v in curve.mean(0)], "untrained": None},
    }
    if all(r["untrained"] is not None for r in runs):
        un = {k: torch.cat([r["untrained"]["values"][k] for r in runs]) for k in ("energy_final", "energy_mean")}
        un_curve = torch.cat([r["untrained"]["energy_curve"][:, : T + 1] for r in runs])
        e = {}
        for which in ("final", "mean"):
            trained, untrained = float(values[f"energy_{which}"].mean()), float(un[f"energy_{which}"].mean())
            e[f"trained_{which}"], e[f"untrained_{which}"] = trained, untrained
            e[f"gain_{which}_pct"] = energy_gain_pct(trained, untrained)
        out["energy"] = {k: e[k] for k in ("trained_final", "untrained_final", "gain_final_pct",
                                           "trained_mean", "untrained_mean", "gain_mean_pct")}
        out["energy_curve"]["untrained"] = [float(v) for v in un_curve.mean(0)]
    return out


def energy_gain_pct(trained: float, untrained: float) -> float | None:
    """``100 (trained / untrained - 1)``: how much more residual energy the trained policy
    keeps, in %; ``None`` when ``untrained`` is 0 (or either is NaN)."""
    if untrained == 0 or math.isnan(trained) or math.isnan(untrained):
        return None
    return 100.0 * (trained / untrained - 1.0)


# ----------------------------------------------------------------------------- figures


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)


def _figures(key: str, group: dict, runs: list[dict], out_dir: Path) -> dict[str, Path]:
    first = runs[0]
    cfg, M = first["cfg"], first["M"]
    env = load_env_config(cfg.env)
    actor = cfg.method.get("actor")
    leader = M - 1 if actor is not None and actor.get("actor") == "leader_commnet" else None
    n_ep = sum(r["energy_curve"].shape[0] for r in runs)
    T = len(group["energy_curve"]["trained"]) - 1
    stem = out_dir / _slug(key.replace("/", "_"))
    name = f"{group['method']} ({group['env']})"
    out: dict[str, Path] = {}
    trained = torch.cat([r["energy_curve"][:, : T + 1] for r in runs]).numpy()
    untrained = (torch.cat([r["untrained"]["energy_curve"][:, : T + 1] for r in runs]).numpy()
                 if group["energy"] is not None else None)
    out[f"{key}/energy"] = plots.plot_energy(
        trained, untrained, Path(f"{stem}_energy.png"), dt_s=env.dt_s,
        title=f"{name}: agents' residual energy, {len(runs)} run(s) × {n_ep // len(runs)} episodes",
        trained_label="random actions" if untrained is None else "trained (greedy)")
    rec = first["record"]
    where = f"first evaluation episode of {Path(first['path']).name}"
    out[f"{key}/map"] = plots.plot_map_grid(rec, env, M, Path(f"{stem}_map.png"), leader=leader,
                                            title=f"{name}: UAV-BS positions, {where}")
    out[f"{key}/altitude"] = plots.plot_altitude(rec, M, Path(f"{stem}_altitude.png"), levels=env.altitude_levels_m,
                                                 leader=leader, title=f"{name}: agents' altitude, {where}")
    out[f"{key}/per_agent"] = plots.plot_per_agent(group["per_agent"]["return"], group["per_agent"]["qos"],
                                                   Path(f"{stem}_per_agent.png"), leader=leader,
                                                   title=f"{name}: per-agent return and served QoS over {n_ep} episodes")
    per_agent = torch.cat([r["served_per_agent"][:, : T + 1] for r in runs]).mean(0).numpy()
    nonagents = torch.cat([r["served_nonagents"][:, : T + 1] for r in runs]).mean(0).numpy()
    out[f"{key}/served"] = plots.plot_served(per_agent, nonagents, Path(f"{stem}_served.png"), leader=leader,
                                             title=f"{name}: UEs served per time step ({n_ep} episodes)")
    gif = Path(f"{stem}_episode.gif")
    frames = plots.animate_episode(rec, env, M, gif, leader=leader, title=f"{name}: {where}")
    out[f"{key}/episode_gif"] = gif
    _log_frames(run_dir_of_path(Path(first["path"])), frames, step=first["ckpt_episodes"])
    return out


def run_dir_of_path(path: Path) -> Path:
    """The run directory of what was given: itself, or the directory a checkpoint file belongs to."""
    return path if path.is_dir() else run_dir_of(path)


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


# ----------------------------------------------------------------------------- JSON


def to_jsonable(obj: Any) -> Any:
    """The result of :func:`evaluate_runs` with paths as strings, tuples as lists and
    non-finite floats as ``None`` (strict JSON)."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


__all__ = ["METRICS", "PAPER_ENERGY_GAIN_PCT", "energy_gain_pct", "evaluate_runs", "greedy_rollout", "load_trained",
           "to_jsonable", "untrained_like"]
