"""The configs of one BenchMARL run (:func:`uavmarl.integrations.benchmarl.run_experiment`): the
algorithm's, the two models' and the experiment's, built from BenchMARL's YAML defaults with this
project's :data:`RUN_DEFAULTS` and the caller's overrides, checked before any work; and the run's
own ``config.yaml`` record of them. Needs BenchMARL's venv, as the runner does."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from omegaconf import OmegaConf

from uavmarl.schema import CONFIG_DIR

# BenchMARL's defaults (benchmarl/conf/experiment/base_experiment.yaml) except for these: the
# budget and sampling layout of this project's quick trainer (64 worlds, 8192 episodes of 40
# steps = 327,680 frames, a greedy evaluation on 64 worlds every 8 iterations), batches of whole
# episodes (2 per world) and local logging only
RUN_DEFAULTS = dict(
    max_n_frames=327_680,
    on_policy_collected_frames_per_batch=5_120, on_policy_n_envs_per_worker=64,
    off_policy_collected_frames_per_batch=5_120, off_policy_n_envs_per_worker=64,
    evaluation_interval=40_960, evaluation_episodes=64,
    loggers=["csv"], create_json=True, render=False, checkpoint_interval=0, checkpoint_at_end=False,
)


def plain(x: Any) -> Any:
    """``x`` with dataclasses, classes and other objects turned into YAML-able values."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: plain(getattr(x, f.name)) for f in dataclasses.fields(x)}
    if isinstance(x, Mapping):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    if isinstance(x, type):
        return f"{x.__module__}.{x.__qualname__}"
    return str(x)


def label(method: str) -> dict[str, str]:
    """The ``label`` and ``color`` that configs/benchmarl/labels.yaml gives ``method`` (``benchmarl_<key>``),
    written into the run's own config.yaml; an unlisted one gets ``<KEY> (BenchMARL)`` and no colour."""
    key = method.removeprefix("benchmarl_")
    entry = OmegaConf.load(CONFIG_DIR / "benchmarl" / "labels.yaml").get(key) or {}
    return {"label": str(entry.get("label", f"{key.upper()} (BenchMARL)")), "color": str(entry.get("color", ""))}


def override(obj: Any, overrides: Mapping[str, Any], what: str) -> Any:
    """``obj`` (a dataclass) with ``overrides`` applied; unknown fields raise a ValueError."""
    fields = {f.name for f in dataclasses.fields(obj)}
    unknown = sorted(set(overrides) - fields)
    if unknown:
        raise ValueError(f"{what}: unknown field(s) {unknown}; known fields are {sorted(fields)}")
    return dataclasses.replace(obj, **dict(overrides))


@dataclass
class RunConfigs:
    """What :func:`configs` builds: BenchMARL's config objects and what the run derives from them."""

    algorithm: Any  # the algorithm's config
    model: Any  # the policy model's
    critic: Any  # the critic model's
    experiment: Any  # ExperimentConfig
    frames: int  # the run's frames
    name: str  # the run's method.name: benchmarl_<algorithm>[_<model>]


def configs(algorithm: str, model: str, critic_model: str, device: str, run_dir: Path, *,
            experiment_overrides=None, algorithm_overrides=None, model_overrides=None, critic_model_overrides=None) -> RunConfigs:
    """The run's configs, checked: every name and field, discrete actions, an evaluation at the end."""
    from benchmarl.algorithms import algorithm_config_registry
    from benchmarl.experiment import ExperimentConfig
    from benchmarl.models import model_config_registry

    from uavmarl.integrations.benchmarl_commnet import CommNetConfig

    models = {**model_config_registry, "commnet": CommNetConfig}
    if algorithm not in algorithm_config_registry:
        raise ValueError(f"algorithm must be one of {sorted(algorithm_config_registry)}, got {algorithm!r}")
    for what, name in (("model", model), ("critic model", critic_model)):
        if name not in models:
            raise ValueError(f"{what} must be one of {sorted(models)}, got {name!r}")
    algo_cfg = override(algorithm_config_registry[algorithm].get_from_yaml(), algorithm_overrides or {}, "algorithm")
    if not algo_cfg.supports_discrete_actions():
        raise ValueError(f"algorithm {algorithm!r} needs continuous actions; the uavbs task has 7 discrete actions")
    model_cfg = override(models[model].get_from_yaml(), model_overrides or {}, "model")
    critic_cfg = override(models[critic_model].get_from_yaml(), critic_model_overrides or {}, "critic model")
    exp_cfg = override(ExperimentConfig.get_from_yaml(), {**RUN_DEFAULTS, "sampling_device": device, "train_device": device,
                                                          "buffer_device": device, "save_folder": str(run_dir / "benchmarl")},
                       "experiment")
    exp_cfg = override(exp_cfg, experiment_overrides or {}, "experiment")
    on_policy = algo_cfg.on_policy()
    exp_cfg.validate(on_policy)
    frames, interval = exp_cfg.get_max_n_frames(on_policy), exp_cfg.evaluation_interval
    if exp_cfg.evaluation and frames % interval:
        raise ValueError(f"experiment: max_n_frames ({frames}) must be a multiple of evaluation_interval ({interval}) "
                         "so that the last iteration is evaluated")
    name = f"benchmarl_{algorithm}" + ("" if model == "mlp" else f"_{model}")  # MAPPO + CommNet is benchmarl_mappo_commnet
    return RunConfigs(algo_cfg, model_cfg, critic_cfg, exp_cfg, frames, name)


def record(c: RunConfigs, *, algorithm: str, model: str, critic_model: str, seed: int, device: str, env_cfg: dict,
           task: str, task_config: dict) -> dict:
    """The run's ``config.yaml``: what ``uavmarl.evaluation.runs.load_run`` reads, BenchMARL's settings
    under ``method.benchmarl`` and ``trainer.experiment``, and the versions."""
    import benchmarl
    import tensordict
    import torch
    import torchrl

    T = int(env_cfg["episode_steps"])
    return {
        "seed": int(seed), "device": device, "num_envs": c.experiment.n_envs_per_worker(c.algorithm.on_policy()),
        "env": env_cfg,
        # BenchMARL's settings sit under method.benchmarl: method.algorithm names this project's own
        # algorithms (uavmarl.schema.METHODS), and a BenchMARL run is none of them
        "method": {"name": c.name, **label(c.name), "framework": "benchmarl",
                   "benchmarl": {"algorithm": algorithm, "algorithm_config": plain(c.algorithm), "model": model,
                                 "model_config": plain(c.model), "critic_model": critic_model,
                                 "critic_model_config": plain(c.critic)}},
        "trainer": {"name": "benchmarl", "episodes": c.frames // T, "frames": c.frames, "experiment": plain(c.experiment)},
        "task": {"name": f"uavbs/{task.lower()}", **plain(task_config)},
        "versions": {"benchmarl": str(benchmarl.__version__), "torchrl": str(torchrl.__version__),
                     "tensordict": str(tensordict.__version__), "torch": str(torch.__version__)},
    }
