"""What a resumed run takes from its checkpoint: the config (with the few overrides a resume may
give) and the state of every generator; :func:`uavmarl.training.train` calls these.

The generators restored are torch's global CPU generator (exploration, the replay buffer's
sampler), on CUDA every CUDA generator, and the training and evaluation worlds' own
(docs/model.md, "Resume").
"""
from __future__ import annotations

from pathlib import Path

import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from uavmarl.envs import UAVBSEnv
from uavmarl.run_dir import RunDir
from uavmarl.training.checkpoint import read_checkpoint, resolve_checkpoint, seed_from_state

# what a resumed run may change: its length (to extend it), where it runs, and two settings that
# do not change results; `resume` itself names the run
RESUMABLE = ("trainer.episodes", "trainer.max_minutes", "device", "trainer.progress", "trainer.num_threads")


def generators(env: UAVBSEnv, eval_env: UAVBSEnv) -> dict:
    """The state of every generator a run draws from, for its checkpoint: torch's global CPU
    generator (exploration, the replay buffer's sampler), on CUDA every CUDA generator, and the
    training and evaluation worlds' own."""
    state = dict(rng=torch.get_rng_state(), env_rng=env.rng_state, eval_rng=eval_env.rng_state, device=str(env.device))
    if env.device.type == "cuda":
        state["cuda_rng"] = torch.cuda.get_rng_state_all()
    return state


def restore_generators(ckpt: dict, env: UAVBSEnv, eval_env: UAVBSEnv) -> None:
    """Set the generators to the checkpoint's :func:`generators`. A run resumed on another device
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


def resume_config(saved: DictConfig, given: DictConfig, overrides: list[str] | None, path: Path) -> DictConfig:
    """The checkpoint's config with the overrides of :data:`RESUMABLE` applied; any other key the
    overrides change raises ``ValueError`` naming it. ``overrides`` ``None`` (a call from code
    with a composed config): every key where ``given`` differs from ``saved`` counts as given.
    ``saved`` is in today's schema already (:func:`~uavmarl.training.checkpoint.upgrade_config`)."""
    saved = saved.copy()
    diffs = _differences(saved, given)
    if overrides is not None:
        keys = [k for k in map(_override_key, overrides) if k != "resume"]
        diffs = [d for d in diffs if any(d == k or d.startswith(k + ".") for k in keys)]
    refused = [d for d in diffs if d not in RESUMABLE]
    if "method.name" in refused:
        raise ValueError(f"resume: the run in {path} trains {saved.method.name}; a resumed run cannot change its "
                         f"method (got {OmegaConf.select(given, 'method.name')})")
    if refused:
        raise ValueError(f"resume: cannot change {', '.join(refused)} of the run in {path} (a resumed run keeps "
                         f"its config; only {', '.join(RESUMABLE)} may be overridden on resume)")
    for key in diffs:
        OmegaConf.update(saved, key, OmegaConf.select(given, key), merge=False)
    return saved


def resumed(cfg: DictConfig, run_dir: Path, overrides: list[str] | None) -> tuple[DictConfig, Path, dict, Path]:
    """For ``cfg.resume``: ``(config, run directory, checkpoint, checkpoint file)`` of the run it
    continues, the config by :func:`resume_config` from the overrides the run was started with."""
    path = resolve_checkpoint(str(cfg.resume))
    try:  # saved: the original run's config, continued to its own total
        _, ckpt, saved = read_checkpoint(path)
    except ValueError as err:
        raise ValueError(f"resume: {err}") from err
    cfg = resume_config(saved, cfg, _given_overrides(run_dir, overrides), path)
    return cfg, RunDir.of(path).path, ckpt, path


