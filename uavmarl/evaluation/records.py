"""The results table: one ``evaluate()`` of a set of runs into tidy pandas frames, of which every
table, printout, report section and figure of the evaluation is a view
(:mod:`uavmarl.evaluation.views`, :mod:`uavmarl.evaluation.tables`).

:class:`Records` holds

- ``episodes``: one row per greedy evaluation episode of a run, per ``policy`` (``trained``: the
  last checkpoint; ``untrained``: the same network as initialised before training) and per
  ``view`` the leader has of the other agents (below), with the episode metrics of
  :func:`uavmarl.envs.metrics.episode_values`;
- ``steps``: one row per run, ``policy`` and state ``t = 0..T`` on the real view: the UEs served by
  the agents, by each agent and by the non-agents, and the agents' mean battery fraction, each the
  mean over the run's episodes;
- ``skipped``: the runs that could not be evaluated, and why.

The test worlds (:data:`uavmarl.envs.rollout.TEST_SEED`) are played only by
``scripts/results.py collect``, for the reported tables. The leader-view probe (``real``,
``shuffled``: the other agents' rows of world ``e - 1``, ``zeroed``; ``leader_changed``,
``followers_changed``) and the causal influence of communication (``leader_influence``,
``follower_influence``: the mean ``KL(p_j || p)`` over :data:`INTERVENTIONS` heard worlds, nats)
are defined in docs/model.md, "Protocol, provenance and the results table". An actor that reads
only its own row (a DNN leader, Comp1) is unchanged by a view by construction: the control.
Methods without an actor net (Comp1, the references) have NaN influence and entropy.

Progress (one line per run) goes to the ``logging`` logger ``uavmarl.evaluation.records`` at
level INFO.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDictBase

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.config import load_env_config
from uavmarl.envs.metrics import episode_columns, step_columns
from uavmarl.envs.rollout import RANDOM_SEED_OFFSET, UniformRandomPolicy, greedy_episodes
from uavmarl.methods import Method, method_class
from uavmarl.models import LeaderFollowerNet
from uavmarl.run_dir import RunDir
from uavmarl.training.checkpoint import upgrade_config
from uavmarl.training.factory import load_trained, untrained_like

log = logging.getLogger(__name__)

VIEWS = ("real", "shuffled", "zeroed")
INTERVENTIONS = 8  # other worlds whose rows the leader hears at each state, for the causal influence
OBS, ACTION, LOGITS = ("agents", "observation"), ("agents", "action"), ("agents", "logits")
UNKNOWN = "unknown"  # env and method of a run whose config cannot be read


def leader_view(obs: torch.Tensor, view: str, shift: int = 1) -> torch.Tensor:
    """The leader's view ``[E, M, D]`` of observations ``obs [E, M, D]`` (module docstring); ``shuffled``
    gives world ``e`` the other rows of world ``e - shift``."""
    if view == "real":
        return obs
    others = obs[:, :-1]
    others = others.roll(shift, dims=0) if view == "shuffled" else torch.zeros_like(others)
    return torch.cat([others, obs[:, -1:]], dim=1)


def heard_logits(net: torch.nn.Module, obs: torch.Tensor, heard: torch.Tensor) -> torch.Tensor:
    """The logits ``[E, M, A]`` of an actor ``net`` when the leader (agent ``M - 1``) reads ``heard
    [E, M, D]`` instead of ``obs``: a :class:`LeaderFollowerNet` routes it to its leader (whose
    message the broadcast followers then hear); any other net gives the followers their rows of
    ``net(obs)`` and the leader its row of ``net(heard)``."""
    if isinstance(net, LeaderFollowerNet):
        return net(obs, heard=heard)
    return torch.cat([net(obs)[..., :-1, :], net(heard)[..., -1:, :]], dim=-2)


def causal_influence(net: torch.nn.Module, obs: torch.Tensor, interventions: int = INTERVENTIONS) -> torch.Tensor:
    """Each agent's causal influence of what the leader hears (module docstring), ``[E, M]`` nats, at
    the states ``obs [E, M, D]``: intervention ``j = 1..k`` gives the leader world ``e - j``'s
    other rows (``k = min(interventions, E - 1)``, so never its own world's), in one batched pass."""
    E = obs.shape[0]
    k = min(interventions, E - 1)
    if k < 1:
        raise ValueError(f"the causal influence needs at least 2 worlds, got {E}")
    heard = torch.cat([leader_view(obs, "shuffled", shift=j) for j in range(1, k + 1)])  # [k E, M, D]
    logp = torch.log_softmax(heard_logits(net, obs.repeat(k, 1, 1), heard), -1).unflatten(0, (k, E))  # [k, E, M, A]
    log_marginal = torch.logsumexp(logp, 0) - math.log(k)
    return (logp.exp() * (logp - log_marginal)).sum(-1).mean(0).clamp_min(0.0)  # a KL is >= 0; float rounding aside


class LeaderViewPolicy:
    """``policy`` for the followers, ``policy`` on :func:`leader_view` for the leader (agent ``M - 1``);
    records per step whether the leader's (and the followers') action differs from its action on the
    real view, each agent's policy entropy on the real view (nats; for a policy that outputs
    ``logits``) and, given the actor ``net``, each agent's :func:`causal_influence` on the real view.
    With ``net`` a view is applied through :func:`heard_logits` (greedy: the arg max), so that the
    broadcast followers hear the message of the leader's view."""

    def __init__(self, policy, view: str, net: torch.nn.Module | None = None):
        if view not in VIEWS:
            raise ValueError(f"view: must be one of {list(VIEWS)}, got {view!r}")
        self.policy, self.view, self.net = policy, view, net
        self.changed, self.entropy, self.influence = [], [], []

    def __call__(self, td: TensorDictBase) -> TensorDictBase:
        out = self.policy(td.clone(False))
        action = out.get(ACTION)
        if LOGITS in out.keys(True):
            logp = torch.log_softmax(out.get(LOGITS), -1)
            self.entropy.append(-(logp.exp() * logp).sum(-1))  # [E, M]
        obs, seen = td.get(OBS), action
        if self.view != "real" and self.net is not None:
            with torch.no_grad():
                seen = heard_logits(self.net, obs, leader_view(obs, self.view)).argmax(-1)
        elif self.view != "real":
            viewed = td.clone(False)
            viewed.set(OBS, leader_view(obs, self.view))
            seen = torch.cat([action[..., :-1], self.policy(viewed).get(ACTION)[..., -1:]], dim=-1)
        elif self.net is not None:
            with torch.no_grad():
                self.influence.append(causal_influence(self.net, obs))
        self.changed.append(seen != action)  # [E, M]
        td.set(ACTION, seen)
        return td


def play(cfg: DictConfig, method: Method, *, episodes: int, seed: int, view: str = "real",
         device: str = "cpu") -> tuple[TensorDictBase, LeaderViewPolicy]:
    """One greedy episode of ``method`` in each of ``episodes`` worlds ``UAVBSEnv(cfg.env, seed=seed)``
    with the leader's ``view``: ``(rollout [episodes, T] on the CPU, the policy with its per-step
    records)``. The same ``seed`` gives the same worlds (UEs, services, walks, non-agent failures
    do not depend on the actions) for every method. A method without a policy (random) takes
    uniform random actions from a generator seeded with ``seed + 7919`` and has only the ``real``
    view."""
    if method.eval_policy is None and view != "real":
        raise ValueError(f"view={view!r}: {cfg.method.name} has no policy to give a view to")
    if view != "real" and episodes < 2:
        raise ValueError(f"view={view!r} needs at least 2 episodes (worlds to take the others' rows from)")
    env = UAVBSEnv(cfg.env, num_envs=episodes, device=device, seed=seed)
    base = method.eval_policy or UniformRandomPolicy(env.n_agents, seed=seed + RANDOM_SEED_OFFSET, device=env.device)
    policy = LeaderViewPolicy(base, view, net=getattr(method, "actor_net", None))
    return greedy_episodes(env, policy).to("cpu"), policy


def episode_rows(rollout: TensorDictBase, policy: LeaderViewPolicy, n_agents: int) -> pd.DataFrame:
    """One row per episode of ``rollout``: ``episode``, ``view``, the columns of
    :func:`uavmarl.envs.metrics.episode_columns`, ``entropy_agent{m}`` (the policy's mean
    entropy over the steps, nats; NaN without logits: Comp1, the references), ``leader_changed``,
    ``followers_changed``, ``leader_influence`` and ``follower_influence`` (module docstring)."""
    E = rollout.batch_size[0]
    rows: dict[str, Any] = {"episode": range(E), "view": policy.view, **episode_columns(rollout, n_agents)}
    entropy = torch.stack(policy.entropy, 1).mean(1).cpu() if policy.entropy else torch.full((E, n_agents), float("nan"))
    rows.update({f"entropy_agent{m}": col.numpy() for m, col in enumerate(entropy.T)})
    changed = torch.stack(policy.changed, 1).float().mean(1).cpu()  # [E, M]
    rows["leader_changed"] = changed[:, -1].numpy()
    rows["followers_changed"] = changed[:, :-1].mean(-1).numpy()
    influence = torch.stack(policy.influence, 1).mean(1).cpu() if policy.influence else torch.full((E, n_agents), float("nan"))
    rows["leader_influence"] = influence[:, -1].numpy()
    rows["follower_influence"] = influence[:, :-1].mean(-1).numpy()
    return pd.DataFrame(rows)


def step_rows(rollout: TensorDictBase, n_agents: int) -> pd.DataFrame:
    """One row per state ``t = 0..T`` of a real-view rollout: :func:`uavmarl.envs.metrics.step_columns`."""
    return pd.DataFrame({"view": "real", **step_columns(rollout, n_agents)})


@dataclass
class Records:
    """The results table of an evaluation (module docstring). Every row of ``episodes`` and ``steps``
    names its ``run`` (the path as given), ``env``, ``method``, ``seed``, ``actor``, ``learns``,
    ``policy``, ``worlds_seed`` and ``checkpoint_episodes``; groups are (env, method) in the order
    their first run was given."""

    episodes: pd.DataFrame
    steps: pd.DataFrame
    skipped: pd.DataFrame  # run, env, method, reason

    @property
    def groups(self) -> list[tuple[str, str]]:
        """The evaluated (env, method) pairs, in the order their first run was given."""
        return list(dict.fromkeys(zip(self.episodes["env"], self.episodes["method"])))


def evaluate(run_dirs: list[Path], *, episodes: int = 100, seed: int = 12345, views: tuple[str, ...] = ("real",),
             untrained: bool = True, device: str = "cpu") -> Records:
    """Evaluate the last checkpoint of each run greedily in the same ``episodes`` worlds of ``seed``.

    A learning method plays every view of ``views`` and, with ``untrained``, also the real view
    with its network as initialised before training (:func:`untrained_like`), in the same worlds.
    A method without learning (``Method.learns`` false: random, spread, planner) plays the real view
    with its own policy; one that never wrote a checkpoint is rebuilt from its ``config.yaml``. A
    run whose checkpoint is missing, truncated or corrupt, or whose number of agents differs from
    its group's first run, is listed in ``skipped`` (group from its ``config.yaml``, else
    ``unknown``) and the others are still evaluated."""
    for view in views:
        if view not in VIEWS:
            raise ValueError(f"views: each must be one of {list(VIEWS)}, got {view!r}")
    frames: dict[str, list[pd.DataFrame]] = {"episodes": [], "steps": []}
    skipped, agents_of = [], {}
    for i, path in enumerate(map(Path, run_dirs), start=1):
        tic = time.perf_counter()
        try:
            cfg, method, ckpt_episodes = _load(path, device)
        except (FileNotFoundError, ValueError) as err:
            skipped.append((str(path), *_group_of_unloadable(path), str(err)))
            log.info("[%d/%d] %s: skipped: %s", i, len(run_dirs), path, err)
            continue
        group = (str(cfg.env.name), str(cfg.method.name))
        M = load_env_config(cfg.env).n_agents
        if agents_of.setdefault(group, M) != M:
            skipped.append((str(path), *group, f"{M} agents, but the first run of {'/'.join(group)} has {agents_of[group]}"))
            log.info("[%d/%d] %s: skipped: %s", i, len(run_dirs), path, skipped[-1][-1])
            continue
        labels = {"run": str(path), "env": group[0], "method": group[1], "seed": int(cfg.seed), "actor": _actor(cfg),
                  "learns": method.learns, "worlds_seed": seed, "checkpoint_episodes": ckpt_episodes}
        plays = [("trained", method, v) for v in (views if method.learns else ("real",))]
        if untrained and method.learns:
            plays.append(("untrained", untrained_like(cfg, device=device), "real"))
        for name, policy_of, view in plays:
            rollout, policy = play(cfg, policy_of, episodes=episodes, seed=seed, view=view, device=device)
            frames["episodes"].append(episode_rows(rollout, policy, M).assign(policy=name, **labels))
            if view == "real":
                frames["steps"].append(step_rows(rollout, M).assign(policy=name, **labels))
        real = frames["episodes"][-len(plays)]
        log.info("[%d/%d] %s seed %s (%s): return %.1f, support rate %.3f, final energy %.1f %% (%.1f s)",
                 i, len(run_dirs), "/".join(group), cfg.seed, path, real["return"].mean(), real["support_rate"].mean(),
                 100 * real["energy_final"].mean(), time.perf_counter() - tic)
    concat = {k: pd.concat(v, ignore_index=True) if v else pd.DataFrame(columns=["run", "env", "method", "policy", "view"])
              for k, v in frames.items()}
    return Records(concat["episodes"], concat["steps"], pd.DataFrame(skipped, columns=["run", "env", "method", "reason"]))


def _load(path: Path, device: str) -> tuple[DictConfig, Method, int]:
    """``(cfg, method, episodes trained)`` from the run's checkpoint; a method without learning that
    never wrote one is rebuilt from its ``config.yaml``."""
    run = RunDir(path)
    if path.is_dir() and not run.last_checkpoint.exists() and run.config.exists():
        try:
            cfg = upgrade_config(OmegaConf.load(run.config))
            learns = method_class(str(cfg.method.algorithm)).learns
        except Exception:  # an unreadable config: the checkpoint's absence is the error to report
            learns = True
        if not learns:  # built only when it is the method to evaluate
            return cfg, untrained_like(cfg, device=device), 0
    cfg, method, ckpt = load_trained(path, device=device)
    return cfg, method, int(ckpt.get("episodes", 0))


def _actor(cfg: DictConfig) -> str:
    return str(cfg.method.actor.actor) if "actor" in cfg.method else str(cfg.method.algorithm)


def _group_of_unloadable(path: Path) -> tuple[str, str]:
    """``(env, method)`` from the run's ``config.yaml`` when it can be read."""
    try:
        cfg = OmegaConf.load(RunDir.of(path).config)
        return str(cfg.env.name), str(cfg.method.name)
    except Exception:
        return UNKNOWN, UNKNOWN
