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
"""
from __future__ import annotations

import math
import os
import tempfile
import time
from pathlib import Path

import torch
from hydra.core.hydra_config import HydraConfig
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
from uavmarl.training.checkpoint import (
    dump_buffer,
    load_buffer,
    prune_buffers,
    read_checkpoint,
    resolve_checkpoint,
    save_checkpoint,
    seed_from_state,
)
from uavmarl.training.config import validate_train_config
from uavmarl.training.factory import build_training
from uavmarl.training.logger import RunLogger
from uavmarl.training.prioritized import PrioritizedSampler
from uavmarl.training.threads import resolve_num_threads


def evaluate(method: Method, env: UAVBSEnv) -> dict[str, float]:
    """One greedy episode in each of ``env``'s worlds; the episode metrics."""
    with record_function("evaluate"):
        return episode_metrics(greedy_episodes(env, method.eval_policy), env.n_agents)


def _generators(env: UAVBSEnv, eval_env: UAVBSEnv) -> dict:
    """The state of every generator a run draws from, for its checkpoint: torch's global CPU
    generator (exploration, the replay buffer's sampler), on CUDA every CUDA generator, and the
    training and evaluation worlds' own."""
    state = dict(rng=torch.get_rng_state(), env_rng=env.rng_state, eval_rng=eval_env.rng_state, device=str(env.device))
    if env.device.type == "cuda":
        state["cuda_rng"] = torch.cuda.get_rng_state_all()
    return state


def _restore_generators(ckpt: dict, env: UAVBSEnv, eval_env: UAVBSEnv) -> None:
    """Set the generators to the checkpoint's :func:`_generators`. A run resumed on another device
    type seeds the generators of the new device from the saved states instead (a CPU and a CUDA
    generator have different states): it continues reproducibly, not value for value."""
    torch.set_rng_state(ckpt["rng"])
    saved = torch.device(ckpt.get("device") or OmegaConf.create(ckpt["config"]).device)
    moved = saved.type != env.device.type
    for e, key in ((env, "env_rng"), (eval_env, "eval_rng")):
        if moved:
            e.set_seed(seed_from_state(ckpt[key]))
        else:
            e.rng_state = ckpt[key]
    if env.device.type == "cuda":
        cuda = ckpt.get("cuda_rng")
        if cuda is not None and len(cuda) == torch.cuda.device_count():
            torch.cuda.set_rng_state_all(cuda)
        else:  # from a CPU run, or from a machine with another number of GPUs
            torch.cuda.manual_seed_all(seed_from_state(ckpt["rng"]))
    if moved:
        print(f"resume: the run moves from {saved} to {env.device}; it continues from the checkpoint, "
              "but not value for value as it would have on the original device")


def _differences(saved: DictConfig, given: DictConfig) -> list[str]:
    """Dotted keys whose values differ between two configs (``resume`` itself aside)."""
    a = dict(_flatten(OmegaConf.to_container(saved, resolve=True)))
    b = dict(_flatten(OmegaConf.to_container(given, resolve=True)))
    return sorted(k for k in a.keys() | b.keys() if k != "resume" and a.get(k) != b.get(k))


def _flatten(node, prefix: str = ""):
    for k, v in node.items():
        if isinstance(v, dict):
            yield from _flatten(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


# what a resumed run may change: its length (to extend it), where it runs, and two settings that
# do not change results; `resume` itself names the run
RESUMABLE = ("trainer.episodes", "device", "trainer.progress", "trainer.num_threads")


def _override_key(override: str) -> str:
    """The dotted key of a Hydra override string (``+a.b=1``, ``~a.b``, ``group@pkg=opt``)."""
    return override.lstrip("+~").split("=", 1)[0].split("@", 1)[0]


def _given_overrides(run_dir: Path, overrides) -> list[str] | None:
    """The overrides the run was started with: ``overrides`` if given, else Hydra's task overrides
    when ``train`` runs inside the ``@hydra.main`` job writing to ``run_dir``, else ``None``."""
    if overrides is not None:
        return [str(o) for o in overrides]
    if HydraConfig.initialized():
        hydra_cfg = HydraConfig.get()
        if Path(hydra_cfg.runtime.output_dir).resolve() == Path(run_dir).resolve():
            return list(hydra_cfg.overrides.task)
    return None


def _resume_config(saved: DictConfig, given: DictConfig, overrides: list[str] | None, path: Path) -> DictConfig:
    """The checkpoint's config with the overrides of :data:`RESUMABLE` applied; any other key the
    overrides change raises ``ValueError`` naming it. ``overrides`` ``None`` (a call from code
    with a composed config): every key where ``given`` differs from ``saved`` counts as given."""
    diffs = _differences(saved, given)
    if overrides is not None:
        keys = [k for k in map(_override_key, overrides) if k != "resume"]
        diffs = [d for d in diffs if any(d == k or d.startswith(k + ".") for k in keys)]
    refused = [d for d in diffs if d not in RESUMABLE]
    if refused:
        raise ValueError(f"resume: cannot change {', '.join(refused)} of the run in {path} (a resumed run keeps "
                         f"its config; only {', '.join(RESUMABLE)} may be overridden on resume)")
    cfg = saved.copy()
    for key in diffs:
        OmegaConf.update(cfg, key, OmegaConf.select(given, key), merge=False)
    return cfg


def train(cfg: DictConfig, run_dir: Path, *, overrides: list[str] | None = None) -> dict[str, float]:
    """Train ``cfg.method`` on ``cfg.env`` for ``cfg.trainer.episodes`` episodes; logs and
    checkpoints go to ``run_dir`` (to the original run's directory when resuming).
    Returns the last logged metrics.

    With ``cfg.resume`` the run continues from its checkpoint with the checkpoint's config, to
    its own total; of the overrides it was started with, those of :data:`RESUMABLE` are applied
    and any other that changes the config raises ``ValueError`` naming the keys. ``overrides``:
    those override strings (``"trainer.episodes=2048"``); by default Hydra's, when ``train``
    runs inside the ``@hydra.main`` job of ``run_dir``, else every difference from the
    checkpoint's config counts as an override."""
    validate_train_config(cfg)
    cfg.env.name = scenario_name(cfg.env)  # an overridden world is reported apart from the named one
    ckpt = None
    if cfg.get("resume"):
        path = resolve_checkpoint(str(cfg.resume))
        try:  # saved: the original run's config, continued to its own total
            _, ckpt, saved = read_checkpoint(path)
        except ValueError as err:
            raise ValueError(f"resume: {err}") from err
        cfg = _resume_config(saved, cfg, _given_overrides(run_dir, overrides), path)
        run_dir = RunDir.of(path).path
    try:  # an unwritable or full output directory fails here, before any work
        run_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=run_dir) as probe:
            probe.write(b"\0" * 4096)
            probe.flush()
            os.fsync(probe.fileno())
    except OSError as err:
        raise OSError(err.errno, f"output directory {run_dir} is not writable ({err.strerror or err}); "
                                 "choose another with hydra.run.dir=... or free some space") from err
    t = cfg.trainer
    torch.set_num_threads(resolve_num_threads(t.num_threads))

    setup = build_training(cfg, build=build_method)  # seeds torch with cfg.seed, then env, eval_env, method
    env, eval_env, method = setup.env, setup.eval_env, setup.method
    frames_per_batch, iterations = setup.frames_per_batch, setup.iterations  # one whole episode per world
    start = 0
    run = RunDir(run_dir)
    checkpoints = run.checkpoints
    # trainer.priority_alpha > 0: prioritized replay (uavmarl.training.prioritized), else TorchRL's uniform sampler
    sampler = (PrioritizedSampler(t.buffer_size, t.priority_alpha, t.priority_beta, device=env.device)
               if t.priority_alpha > 0 else RandomSampler())
    buffer = TensorDictReplayBuffer(storage=LazyTensorStorage(t.buffer_size, device=env.device), sampler=sampler,
                                    batch_size=t.batch_size)
    if ckpt is not None:
        method.load_state_dict(ckpt["method"])
        start = ckpt["iteration"]
    if start >= iterations:
        raise ValueError(f"resume: the run at {run_dir} already finished its {iterations} iterations")
    if ckpt is not None and ckpt.get("buffer"):
        load_buffer(buffer, checkpoints, ckpt["buffer"])
    elif ckpt is not None and method.learns:
        print(f"resume: {path} holds no replay buffer (trainer.checkpoint_buffer=false, or an older version): "
              "it restarts empty, so the resumed run is not the uninterrupted one")

    # reset_at_each_iter: each batch starts from freshly reset worlds, so a resumed run's first
    # batch is the uninterrupted run's (the module docstring); the generators are restored after
    # the collector's construction, which resets the worlds and may draw from torch's generator
    collector = Collector(env, method.collect_policy, frames_per_batch=frames_per_batch,
                          total_frames=(iterations - start) * frames_per_batch, postproc=expand_done_to_agents,
                          exploration_type=ExplorationType.RANDOM, auto_register_policy_transforms=False,
                          reset_at_each_iter=True)
    if ckpt is not None:
        _restore_generators(ckpt, env, eval_env)
    logger = RunLogger(run_dir, cfg.get("logger"), resume_step=start * cfg.num_envs if ckpt is not None else None)
    if ckpt is None:
        run.config.write_text(OmegaConf.to_yaml(cfg))
    write_provenance(run_dir, resumed=ckpt is not None)  # the commit, dirty tree and versions
    bar = tqdm(total=iterations, initial=start, desc=f"{cfg.method.name}/{cfg.env.name}", unit="it",
               disable=not t.progress, dynamic_ncols=True)
    metrics: dict[str, float] = {}
    last_eval = float("nan")  # last greedy return, for the progress bar
    if ckpt is None and t.eval_every:  # the untrained policy, at step 0
        untrained = evaluate(method, eval_env)
        logger.log({f"eval/{k}": v for k, v in untrained.items()}, step=0)
        last_eval = untrained["return"]
    try:
        train_s = float(ckpt.get("train_s", 0.0)) if ckpt is not None else 0.0
        tic = time.perf_counter()
        for it, batch in enumerate(collector, start=start + 1):
            episodes = it * cfg.num_envs
            metrics = {f"train/{k}": v for k, v in episode_metrics(batch, env.n_agents).items()}
            if method.learns:
                # without the collector's trajectory ids: bookkeeping the losses do not read,
                # renumbered by a resumed collector
                losses = method.learn(batch.exclude("collector"), buffer, warm=episodes > t.warmup_episodes)
                if losses:
                    metrics.update({f"loss/{k}": v for k, v in losses.items()})
                    bad = sorted(k for k, v in metrics.items() if k.startswith("loss/") and not math.isfinite(v))
                    if bad:
                        last = run.last_checkpoint
                        raise RuntimeError(f"non-finite loss at iteration {it} (episodes {episodes}): "
                                           + ", ".join(f"{k} = {metrics[k]}" for k in bad) + "; training stopped, "
                                           + (f"the last good checkpoint {last} is kept" if last.exists() else "no checkpoint was written yet"))
                collector.update_policy_weights_()
            method.after_batch(batch.numel())
            if method.exploration is not None:
                metrics["train/epsilon"] = method.epsilon
            toc = time.perf_counter()
            metrics["time/fps"] = batch.numel() / (toc - tic)
            train_s += toc - tic
            metrics["time/train_s"] = train_s  # collection and updates so far, evaluations and checkpoints left out
            metrics["time/episodes"] = float(episodes)
            if t.eval_every and (it % t.eval_every == 0 or it == iterations):
                metrics.update({f"eval/{k}": v for k, v in evaluate(method, eval_env).items()})
                last_eval = metrics["eval/return"]
            with record_function("log"):
                logger.log(metrics, step=episodes)
            if it % t.checkpoint_every == 0 or it == iterations:
                if isinstance(logger.backend, TensorboardLogger):  # its events up to this step on disk
                    logger.backend.experiment.flush()  # before a checkpoint says they were logged
                # the buffer directory first, then last.pt naming it: a kill between the two
                # leaves the previous last.pt and its own buffer directory
                name = dump_buffer(buffer, checkpoints, it) if len(buffer) and t.checkpoint_buffer else None
                state = dict(iteration=it, episodes=episodes, method=method.state_dict(), buffer=name, train_s=train_s,
                             **_generators(env, eval_env), config=OmegaConf.to_yaml(cfg))
                save_checkpoint(state, run.last_checkpoint)
                prune_buffers(checkpoints, keep=name)
            bar.set_postfix({"return": f"{metrics['train/return']:.0f}", "tau": f"{metrics['train/support_rate']:.2f}",
                             "eval": f"{last_eval:.0f}", "fps": f"{metrics['time/fps']:.0f}"})
            bar.update(1)
            tic = time.perf_counter()
        if t.final_eval_envs:  # held-out worlds, the same for every run: the objective of tuning studies
            held_out = UAVBSEnv(cfg.env, num_envs=t.final_eval_envs, device=cfg.device, seed=t.final_eval_seed)
            final = {f"final/{k}": v for k, v in evaluate(method, held_out).items()}
            logger.log(final, step=iterations * cfg.num_envs)
            metrics.update(final)
    finally:
        bar.close()
        collector.shutdown()
        logger.close()
    return metrics
