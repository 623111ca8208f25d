"""The training loop: collect whole episodes with a TorchRL ``Collector``, store them in a
replay buffer, take gradient steps, evaluate greedily, log and checkpoint.

Read top to bottom, one iteration is: ``num_envs`` episodes collected with exploration ->
episode metrics -> replay buffer -> ``updates_per_batch`` gradient steps (each also a target
update step) -> exploration annealed -> every ``eval_every`` iterations a greedy evaluation
-> log at step = episodes so far -> every ``checkpoint_every`` iterations a checkpoint.
The untrained policy is evaluated once before the first iteration and logged at step 0.

Resume is exact: a run killed at any moment and continued with ``resume=<run dir>`` logs the
same metrics and reaches the same weights, value for value, as the run never interrupted.
What crosses an iteration boundary is all in the checkpoint (:mod:`uavmarl.training.checkpoint`):
the method's state, the replay buffer (its ``state_dict``, packed), and every generator in use
(torch's global CPU generator, which also drives the buffer's sampler and the exploration, the
CUDA generators on a CUDA device, the training and evaluation worlds' own generators). The worlds
themselves carry nothing across: every iteration's batch starts from freshly reset worlds
(``Collector(reset_at_each_iter=True)``), in a new and in a resumed run alike, so the world state
at the start of an iteration is a function of the env generator alone, restored after the
collector's own construction-time reset.

A run ends at whichever budget comes first: ``trainer.episodes``, or ``trainer.max_minutes`` of the
loop's wall clock (evaluations and checkpoints included; the clock carries across a resume).
Exploration anneals over whichever budget is further on (:meth:`Method.after_batch`). A run with a
time budget is not reproducible value for value: where it stops, and its epsilon, follow the clock.
"""
from __future__ import annotations

import math
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from torch.profiler import record_function
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, RandomSampler, TensorDictReplayBuffer
from torchrl.envs.utils import ExplorationType
from torchrl.record.loggers import TensorboardLogger
from tqdm import tqdm

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.config import scenario_name
from uavmarl.envs.metrics import episode_metrics
from uavmarl.envs.rollout import greedy_episodes
from uavmarl.methods import Method, build_method, expand_done_to_agents
from uavmarl.provenance import write_provenance
from uavmarl.run_dir import RunDir
from uavmarl.training.checkpoint import dump_buffer, load_buffer, prune_buffers, save_checkpoint
from uavmarl.training.config import validate_train_config
from uavmarl.training.factory import build_training
from uavmarl.training.logger import RunLogger
from uavmarl.training.prioritized import PrioritizedSampler
from uavmarl.training.resume import generators, restore_generators, resumed
from uavmarl.training.threads import resolve_num_threads


def evaluate(method: Method, env: UAVBSEnv) -> dict[str, float]:
    """One greedy episode in each of ``env``'s worlds; the episode metrics."""
    with record_function("evaluate"):
        return episode_metrics(greedy_episodes(env, method.eval_policy), env.n_agents)


@dataclass
class Budget:
    """How long a run trains: ``iterations`` (None: no episode budget) or ``seconds`` of the loop's
    wall clock (None: no time budget), whichever ends first; ``wall_s``: the clock so far."""

    iterations: int | None
    seconds: float | None
    wall_s: float = 0.0

    def time_done(self) -> float:
        """The share of the time budget spent (0 without one)."""
        return 0.0 if self.seconds is None else min(1.0, self.wall_s / self.seconds)

    def ends(self, iteration: int) -> bool:
        """Whether the run ends with ``iteration`` (one of the budgets is spent)."""
        return ((self.iterations is not None and iteration >= self.iterations)
                or (self.seconds is not None and self.wall_s >= self.seconds))


def _writable(run_dir: Path) -> None:
    """Fail before any work if ``run_dir`` cannot be made or written (unwritable, full disk)."""
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=run_dir) as probe:
            probe.write(b"\0" * 4096)
            probe.flush()
            os.fsync(probe.fileno())
    except OSError as err:
        raise OSError(err.errno, f"output directory {run_dir} is not writable ({err.strerror or err}); "
                                 "choose another with hydra.run.dir=... or free some space") from err


def _buffer(t: DictConfig, device) -> TensorDictReplayBuffer:
    """The run's replay buffer: prioritized (``trainer.priority_alpha`` > 0,
    :mod:`uavmarl.training.prioritized`), else TorchRL's uniform sampler."""
    sampler = (PrioritizedSampler(t.buffer_size, t.priority_alpha, t.priority_beta, device=device)
               if t.priority_alpha > 0 else RandomSampler())
    return TensorDictReplayBuffer(storage=LazyTensorStorage(t.buffer_size, device=device), sampler=sampler,
                                  batch_size=t.batch_size)


def _restore(ckpt: dict, method: Method, buffer, run: RunDir, budget: Budget, path: Path) -> int:
    """A resumed run's method, buffer and clock from ``ckpt``; the iteration it continues after."""
    method.load_state_dict(ckpt["method"])
    start = ckpt["iteration"]
    budget.wall_s = float(ckpt.get("wall_s", 0.0))
    if budget.ends(start):
        raise ValueError(f"resume: the run at {run.path} already finished its budget ({start} iterations"
                         f"{f', {budget.wall_s / 60:.1f} minutes' if budget.seconds else ''})")
    if ckpt.get("buffer"):
        load_buffer(buffer, run.checkpoints, ckpt["buffer"])
    elif method.learns:
        print(f"resume: {path} holds no replay buffer (trainer.checkpoint_buffer=false, or an older version): "
              "it restarts empty, so the resumed run is not the uninterrupted one")
    return start


def _learn(method: Method, batch, buffer, it: int, episodes: int, warm: bool, run: RunDir) -> dict[str, float]:
    """The method's update on one collected batch; its loss terms, refused if any is not finite."""
    # without the collector's trajectory ids: bookkeeping the losses do not read, renumbered by a resumed collector
    losses = {f"loss/{k}": v for k, v in method.learn(batch.exclude("collector"), buffer, warm=warm).items()}
    bad = sorted(k for k, v in losses.items() if not math.isfinite(v))
    if bad:
        last = run.last_checkpoint
        raise RuntimeError(f"non-finite loss at iteration {it} (episodes {episodes}): "
                           + ", ".join(f"{k} = {losses[k]}" for k in bad) + "; training stopped, "
                           + (f"the last good checkpoint {last} is kept" if last.exists() else "no checkpoint was written yet"))
    return losses


def _checkpoint(run: RunDir, buffer, logger: RunLogger, state: dict, checkpoint_buffer: bool) -> None:
    """``state`` as the run's last checkpoint, with the replay buffer beside it."""
    if isinstance(logger.backend, TensorboardLogger):  # its events up to this step on disk
        logger.backend.experiment.flush()  # before a checkpoint says they were logged
    # the buffer directory first, then last.pt naming it: a kill between the two leaves the
    # previous last.pt and its own buffer directory
    name = dump_buffer(buffer, run.checkpoints, state["iteration"]) if len(buffer) and checkpoint_buffer else None
    save_checkpoint({**state, "buffer": name}, run.last_checkpoint)
    prune_buffers(run.checkpoints, keep=name)


def train(cfg: DictConfig, run_dir: Path, *, overrides: list[str] | None = None) -> dict[str, float]:
    """Train ``cfg.method`` on ``cfg.env`` until ``cfg.trainer.episodes`` episodes or
    ``cfg.trainer.max_minutes`` minutes, whichever comes first; logs and checkpoints go to
    ``run_dir`` (to the original run's directory when resuming). Returns the last logged metrics.

    With ``cfg.resume`` the run continues from its checkpoint with the checkpoint's config, to
    its own total; of the overrides it was started with, those of
    :data:`uavmarl.training.resume.RESUMABLE` are applied and any other that changes the config
    raises ``ValueError`` naming the keys. ``overrides``: those override strings
    (``"trainer.episodes=2048"``); by default Hydra's, when ``train`` runs inside the
    ``@hydra.main`` job of ``run_dir``, else every difference from the checkpoint's config counts."""
    validate_train_config(cfg)
    OmegaConf.resolve(cfg)  # the presets' ${untimed:...}: the run records its budget as values
    cfg.env.name = scenario_name(cfg.env)  # an overridden world is reported apart from the named one
    if str(cfg.method.get("module") or "").endswith(".py"):  # the run records where its method's code is
        cfg.method.module = str(Path(cfg.method.module).resolve())
    ckpt = path = None
    if cfg.get("resume"):
        cfg, run_dir, ckpt, path = resumed(cfg, run_dir, overrides)
    _writable(run_dir)
    t = cfg.trainer
    torch.set_num_threads(resolve_num_threads(t.num_threads))
    setup = build_training(cfg, build=build_method)  # seeds torch with cfg.seed, then env, eval_env, method
    env, eval_env, method = setup.env, setup.eval_env, setup.method
    max_minutes = t.get("max_minutes")
    budget = Budget(setup.iterations, None if max_minutes is None else 60.0 * max_minutes)
    run, buffer = RunDir(run_dir), _buffer(t, env.device)
    start = 0 if ckpt is None else _restore(ckpt, method, buffer, run, budget, path)
    # reset_at_each_iter: each batch starts from freshly reset worlds, so a resumed run's first
    # batch is the uninterrupted run's (the module docstring); the generators are restored after
    # the collector's construction, which resets the worlds and may draw from torch's generator
    left = -1 if budget.iterations is None else (budget.iterations - start) * setup.frames_per_batch
    collector = Collector(env, method.collect_policy, frames_per_batch=setup.frames_per_batch, total_frames=left,
                          postproc=expand_done_to_agents, exploration_type=ExplorationType.RANDOM,
                          auto_register_policy_transforms=False, reset_at_each_iter=True)
    if ckpt is not None:
        restore_generators(ckpt, env, eval_env)
    logger = RunLogger(run_dir, cfg.get("logger"), resume_step=start * cfg.num_envs if ckpt is not None else None)
    if ckpt is None:
        run.config.write_text(OmegaConf.to_yaml(cfg))
    write_provenance(run_dir, resumed=ckpt is not None)  # the commit, dirty tree and versions
    bar = tqdm(total=budget.iterations, initial=start, desc=f"{cfg.method.name}/{cfg.env.name}", unit="it",
               disable=not t.progress, dynamic_ncols=True)
    try:
        return _iterations(cfg, setup, budget, collector, buffer, logger, run, bar, start, ckpt)
    finally:
        bar.close()
        collector.shutdown()
        logger.close()


def _iterations(cfg, setup, budget: Budget, collector, buffer, logger: RunLogger, run: RunDir, bar, start: int,
                ckpt: dict | None) -> dict[str, float]:
    """The iterations of :func:`train` from ``start`` until the budget ends, then the held-out evaluation."""
    t, env, eval_env, method = cfg.trainer, setup.env, setup.eval_env, setup.method
    clock = time.perf_counter() - budget.wall_s  # the loop's wall clock, carried across a resume
    last_eval = float("nan")  # last greedy return, for the progress bar
    if ckpt is None and t.eval_every:  # the untrained policy, at step 0
        untrained = evaluate(method, eval_env)
        logger.log({f"eval/{k}": v for k, v in untrained.items()}, step=0)
        last_eval = untrained["return"]
    train_s = float(ckpt.get("train_s", 0.0)) if ckpt is not None else 0.0
    metrics: dict[str, float] = {}
    it = start
    tic = time.perf_counter()
    for it, batch in enumerate(collector, start=start + 1):
        episodes = it * cfg.num_envs
        metrics = {f"train/{k}": v for k, v in episode_metrics(batch, env.n_agents).items()}
        if method.learns:
            metrics.update(_learn(method, batch, buffer, it, episodes, episodes > t.warmup_episodes, run))
            collector.update_policy_weights_()
        budget.wall_s = time.perf_counter() - clock
        method.after_batch(batch.numel(), budget.time_done())
        if method.exploration is not None:
            metrics["train/epsilon"] = method.epsilon
        toc = time.perf_counter()
        metrics["time/fps"] = batch.numel() / (toc - tic)
        train_s += toc - tic
        metrics["time/train_s"] = train_s  # collection and updates so far, evaluations and checkpoints left out
        metrics["time/episodes"] = float(episodes)
        last = budget.ends(it)
        if t.eval_every and (it % t.eval_every == 0 or last):
            metrics.update({f"eval/{k}": v for k, v in evaluate(method, eval_env).items()})
            last_eval = metrics["eval/return"]
        with record_function("log"):
            logger.log(metrics, step=episodes)
        if it % t.checkpoint_every == 0 or last:
            budget.wall_s = time.perf_counter() - clock
            _checkpoint(run, buffer, logger, dict(iteration=it, episodes=episodes, method=method.state_dict(),
                                                  train_s=train_s, wall_s=budget.wall_s, **generators(env, eval_env),
                                                  config=OmegaConf.to_yaml(cfg)), t.checkpoint_buffer)
        left = {} if budget.seconds is None else {"left": f"{max(0.0, budget.seconds - budget.wall_s) / 60:.1f} min"}
        bar.set_postfix({"return": f"{metrics['train/return']:.0f}", "tau": f"{metrics['train/support_rate']:.2f}",
                         "eval": f"{last_eval:.0f}", "fps": f"{metrics['time/fps']:.0f}", **left})
        bar.update(1)
        if last:
            break
        tic = time.perf_counter()
    if t.final_eval_envs:  # held-out worlds, the same for every run: the objective of tuning studies
        held_out = UAVBSEnv(cfg.env, num_envs=t.final_eval_envs, device=cfg.device, seed=t.final_eval_seed)
        final = {f"final/{k}": v for k, v in evaluate(method, held_out).items()}
        logger.log(final, step=it * cfg.num_envs)
        metrics.update(final)
    return metrics
