"""The UAV-BS world as a BenchMARL task, and a runner that writes this project's run directory.

Needs BenchMARL 1.5.2 (torchrl 0.11.1, tensordict 0.11.0) in its own venv; see README,
"BenchMARL and PettingZoo". :class:`UAVBSTask` (``POMDP``, ``FOMDP``) builds
:class:`~uavmarl.envs.UAVBSEnv` unmodified, with an ``ExcludeTransform`` dropping the large
``info`` entries; its config is ``configs/benchmarl/uavbs/<task>.yaml``. One group,
``"agents"``, holds ``agent_0 .. agent_{M-1}``; actions are categorical (7), so BenchMARL's
discrete-action algorithms run on it (MAPPO, IPPO, MASAC, ISAC, QMIX, VDN, IQL).

:func:`run_experiment` runs one BenchMARL experiment and writes, beside BenchMARL's own output
(``benchmarl/``), what ``uavmarl.evaluation.runs.load_run`` reads:
``config.yaml`` (``method.name = benchmarl_<algorithm>``, ``env``, ``seed``,
``trainer.episodes``; BenchMARL's settings under ``method.benchmarl`` and
``trainer.experiment``) and ``metrics.csv`` (long format ``step,name,value``, step = training
episodes so far = frames / ``episode_steps``), with the project's episode metrics
(``uavmarl.envs.metrics.episode_values``: ``return`` summed over agents and steps,
``support_rate``, ``qos_total``, ``overlap``, ...) under ``eval/`` (each BenchMARL evaluation:
greedy, ``evaluation_episodes`` worlds) and ``train/`` (the episodes of each collected batch).
BenchMARL's own ``episode_reward_mean`` is the mean over agents, ``1/M`` of ``eval/return``.
"""
from __future__ import annotations

import csv
import dataclasses
import math
import time
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Mapping

import torch
from benchmarl.environments.common import Task, TaskClass
from benchmarl.experiment import Callback
from omegaconf import OmegaConf
from tensordict import TensorDictBase
from torchrl.data import Composite
from torchrl.envs import EnvBase, ExcludeTransform, Transform

from uavmarl.envs import UAVBSEnv, load_env_config
from uavmarl.envs.config import scenario_name
from uavmarl.envs.metrics import episode_columns, episode_values, step_columns
from uavmarl.envs.metrics import episode_means as project_means
from uavmarl.envs.rollout import TEST_EPISODES, TEST_SEED
from uavmarl.integrations.benchmarl_config import configs, record
from uavmarl.provenance import write_provenance
from uavmarl.run_dir import RunDir
from uavmarl.schema import CONFIG_DIR

TASK_CONFIG_DIR = CONFIG_DIR / "benchmarl" / "uavbs"
GROUP = "agents"
# every info entry of UAVBSEnv, and those that the episode metrics read
INFO_KEYS = ("ue_pos", "uav_pos", "energy", "uav_active", "ue_service", "serving_uav", "rate_mbps", "qos",
             "support_rate", "overlap", "step")
METRIC_INFO_KEYS = ("support_rate", "overlap", "qos", "serving_uav", "energy", "uav_active")


@dataclasses.dataclass
class TaskConfig:
    """Schema of ``configs/benchmarl/uavbs/<task>.yaml``."""

    env: str = "pomdp"  # configs/env/<env>.yaml
    env_overrides: dict = dataclasses.field(default_factory=dict)  # keys of configs/env/pomdp.yaml
    keep_info: list = dataclasses.field(default_factory=lambda: list(METRIC_INFO_KEYS))


def check_task_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """The task config as a plain dict with every field, checked; errors name the field."""
    config = dict(config or {})
    known = {f.name for f in dataclasses.fields(TaskConfig)}
    unknown = sorted(set(config) - known)
    if unknown:
        raise ValueError(f"uavbs task: unknown key(s) {unknown}; known keys are {sorted(known)}")
    out = dataclasses.asdict(TaskConfig(**config))
    if not isinstance(out["env"], str) or not (CONFIG_DIR / "env" / f"{out['env']}.yaml").is_file():
        envs = sorted(p.stem for p in (CONFIG_DIR / "env").glob("*.yaml"))
        raise ValueError(f"uavbs task: env must name one of configs/env/{{{','.join(envs)}}}.yaml, got {out['env']!r}")
    if not isinstance(out["env_overrides"], Mapping):
        raise ValueError(f"uavbs task: env_overrides must be a mapping, got {out['env_overrides']!r}")
    out["env_overrides"] = dict(out["env_overrides"])
    bad = [k for k in out["keep_info"] if k not in INFO_KEYS]
    if bad:
        raise ValueError(f"uavbs task: keep_info {bad} are not info keys of UAVBSEnv {list(INFO_KEYS)}")
    out["keep_info"] = list(out["keep_info"])
    return out


def env_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """The ``UAVBSEnv`` config of a task config: ``configs/env/<env>.yaml`` with
    ``env_overrides`` on top (checked by :func:`uavmarl.envs.load_env_config`)."""
    config = check_task_config(config)
    cfg = OmegaConf.to_container(OmegaConf.load(CONFIG_DIR / "env" / f"{config['env']}.yaml"), resolve=True)
    cfg.pop("defaults", None)
    cfg.update(config["env_overrides"])
    return dataclasses.asdict(load_env_config(cfg))


class UAVBSClass(TaskClass):
    """BenchMARL ``TaskClass`` of the UAV-BS world: ``UAVBSEnv(num_envs=num_envs)`` (already
    batched, so BenchMARL does not wrap it in a SerialEnv), root ``done`` / ``terminated``
    ``[E, 1]`` at ``t = episode_steps``, per-agent rewards ``("agents","reward") [E, M, 1]``."""

    def env_config(self) -> dict[str, Any]:
        return env_config(self.config)

    def get_env_fun(self, num_envs: int, continuous_actions: bool, seed: int | None, device: Any) -> Callable[[], EnvBase]:
        if continuous_actions:
            raise ValueError("the uavbs task has discrete actions only (7 moves); pick a discrete-action algorithm")
        cfg = self.env_config()
        return lambda: UAVBSEnv(cfg, num_envs=num_envs, device=device, seed=seed)

    def supports_continuous_actions(self) -> bool:
        return False

    def supports_discrete_actions(self) -> bool:
        return True

    def has_render(self, env: EnvBase) -> bool:
        return False

    def max_steps(self, env: EnvBase) -> int:
        return int(self.env_config()["episode_steps"])

    def group_map(self, env: EnvBase) -> dict[str, list[str]]:
        return {GROUP: [f"agent_{m}" for m in range(int(self.env_config()["n_agents"]))]}

    def observation_spec(self, env: EnvBase) -> Composite:
        spec = env.full_observation_spec_unbatched.clone()
        if "info" in spec.keys():
            del spec["info"]
        return spec

    def info_spec(self, env: EnvBase) -> Composite | None:
        return None  # the world's info is at the root, not per group; BenchMARL logs its means

    def state_spec(self, env: EnvBase) -> Composite | None:
        return None

    def action_spec(self, env: EnvBase) -> Composite:
        return env.full_action_spec_unbatched

    def action_mask_spec(self, env: EnvBase) -> Composite | None:
        return None

    def get_env_transforms(self, env: EnvBase) -> list[Transform]:
        keep = set(check_task_config(self.config)["keep_info"])
        drop = [("info", k) for k in INFO_KEYS if k not in keep]
        return [ExcludeTransform(*drop)] if drop else []

    @staticmethod
    def env_name() -> str:
        return "uavbs"


class UAVBSTask(Task):
    """The tasks: ``POMDP`` (``configs/env/pomdp.yaml``) and ``FOMDP`` (fully observable)."""

    POMDP = None
    FOMDP = None

    @staticmethod
    def associated_class():
        return UAVBSClass

    def get_from_yaml(self, path: str | None = None) -> UAVBSClass:
        """The task with its config from ``path`` (default ``configs/benchmarl/uavbs/<task>.yaml``)."""
        path = Path(path) if path is not None else TASK_CONFIG_DIR / f"{self.name.lower()}.yaml"
        config = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
        return self.get_task(config=check_task_config(config))


# ----------------------------------------------------------------------------- metrics


def episode_means(episodes: TensorDictBase, n_agents: int) -> dict[str, float]:
    """Means over the rows of ``episodes [B, T]`` (each row one whole episode) of the project's
    episode metrics (``return_agent{m}`` per agent); with some info entries left out of the
    task (``keep_info``), the return and whichever of ``support_rate`` / ``overlap`` remain."""
    info = episodes.get(("next", "info"), None)
    keys = set(info.keys()) if info is not None else set()
    if set(METRIC_INFO_KEYS) <= keys:
        return project_means(episode_values(episodes, n_agents))
    reward = episodes.get(("next", GROUP, "reward")).squeeze(-1)  # [B, T, M]
    out = {"return": float(reward.sum((1, 2)).mean())}
    out.update({f"return_agent{m}": float(v) for m, v in enumerate(reward.sum(1).mean(0))})
    for k in ("support_rate", "overlap"):
        if k in keys:
            out[k] = float(info.get(k).float().mean())
    return out


def batch_metrics(batch: TensorDictBase, n_agents: int, episode_steps: int) -> dict[str, float]:
    """Episode metrics of a collected batch ``[E, steps]``. When every row is whole episodes
    (``steps`` a multiple of ``episode_steps``, dones exactly at their ends, as when BenchMARL's
    frames per batch is a multiple of ``n_envs * episode_steps``) these are :func:`episode_means`
    over them; otherwise only ``return`` (agents' ``episode_reward`` summed, at each done), or
    nothing when no episode ended in the batch."""
    E, steps = batch.batch_size[0], batch.batch_size[-1]
    done = batch.get(("next", "done")).reshape(E, steps)
    if batch.batch_dims == 2 and steps % episode_steps == 0:
        ends = (torch.arange(steps, device=done.device) % episode_steps) == episode_steps - 1
        if bool((done == ends).all()):
            return episode_means(batch.reshape(E * (steps // episode_steps), episode_steps), n_agents)
    ended = batch.get(("next", GROUP, "episode_reward"), None)
    if ended is None or not bool(done.any()):
        return {}
    return {"return": float(ended.reshape(E, steps, n_agents)[done].sum(-1).mean())}


class MetricsCallback(Callback):
    """Appends the project's metrics to ``metrics_path`` (``step,name,value``; step = training
    episodes so far): ``train/*`` for each collected batch, ``eval/*`` for each evaluation and
    for the untrained policy at step 0 (on BenchMARL's evaluation worlds, the same settings),
    ``time/episodes``, ``time/frames``, ``time/fps`` (env steps per second over the
    iteration: collection and updates, BenchMARL's evaluation left out as the trainer leaves out
    its own) and ``time/train_s`` (those seconds summed since the start: the clock of
    equal-wall-time comparisons, like the trainer's). BenchMARL evaluates right after an
    iteration's updates, so an evaluation's time is the time from the last ``on_train_end`` to its
    ``on_evaluation_end``."""

    def __init__(self, metrics_path: Path, n_agents: int, episode_steps: int):
        super().__init__()
        self.path, self.M, self.T = Path(metrics_path), n_agents, episode_steps
        self._last_time: float | None = None
        self._last_frames, self._train_s, self._eval_s = 0, 0.0, 0.0  # _eval_s: evaluation since the last iteration
        self.last_eval: dict[str, float] = {}
        if not self.path.exists():
            self._write([], header=True)

    def _write(self, rows: list[tuple[int, str, float]], header: bool = False) -> None:
        with open(self.path, "a", newline="") as f:
            w = csv.writer(f)
            if header:
                w.writerow(["step", "name", "value"])
            w.writerows([(s, n, f"{v:.6g}") for s, n, v in rows if not math.isnan(v)])

    @property
    def episodes(self) -> int:
        return int(getattr(self.experiment, "total_frames", 0)) // self.T

    def on_setup(self) -> None:
        """Evaluate the untrained policy (step 0), as this project's trainer does; BenchMARL's
        own first evaluation comes after the first iteration's updates."""
        exp = self.experiment
        # on_setup runs inside Experiment.__init__, before total_frames exists (and before a restore)
        if exp.config.evaluation and exp.config.restore_file is None and exp.test_env.batch_size != ():
            from torchrl.envs.utils import ExplorationType, set_exploration_type

            kind = ExplorationType.DETERMINISTIC if exp.config.evaluation_deterministic_actions else ExplorationType.RANDOM
            with torch.random.fork_rng(devices=[]), torch.no_grad(), set_exploration_type(kind):
                rollouts = exp.test_env.rollout(max_steps=exp.max_steps, policy=exp.policy, auto_cast_to_device=True,
                                                break_when_any_done=False)
            self.on_evaluation_end(list(rollouts.unbind(0)))
        self._last_time = time.perf_counter()

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        step = self.episodes
        rows = [(step, f"train/{k}", v) for k, v in batch_metrics(batch, self.M, self.T).items()]
        rows += [(step, "time/episodes", float(step)), (step, "time/frames", float(self.experiment.total_frames))]
        self._write(rows)

    def on_train_end(self, training_td: TensorDictBase, group: str) -> None:
        now = time.perf_counter()
        frames = int(self.experiment.total_frames)
        spent = now - self._last_time - self._eval_s if self._last_time is not None else 0.0
        if spent > 0:
            self._train_s += spent
            self._write([(self.episodes, "time/fps", (frames - self._last_frames) / spent),
                         (self.episodes, "time/train_s", self._train_s)])
        self._last_time, self._last_frames, self._eval_s = now, frames, 0.0

    def on_evaluation_end(self, rollouts: list[TensorDictBase]) -> None:
        if self._last_time is not None:  # not the untrained policy's, from on_setup
            self._eval_s = time.perf_counter() - self._last_time
        whole = [r for r in rollouts if r.batch_size[0] == self.T]
        if not whole:
            return
        metrics = episode_means(torch.stack(whole), self.M)
        self.last_eval = {f"eval/{k}": v for k, v in metrics.items()}
        self._write([(self.episodes, k, v) for k, v in self.last_eval.items()])


# ----------------------------------------------------------------------------- the test worlds


def test_tables(policy: Callable, env_cfg: Mapping[str, Any], *, episodes: int = TEST_EPISODES, seed: int = TEST_SEED,
                device: Any = "cpu") -> tuple[dict[str, list], dict[str, list]]:
    """``policy`` played greedily (deterministic actions) in the ``episodes`` worlds of ``seed`` (the test
    worlds of ``scripts/results.py collect``: the same ``UAVBSEnv(env_cfg, seed=seed)``): the columns of
    its per-episode and per-step tables (:mod:`uavmarl.envs.metrics`)."""
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    env = UAVBSEnv(dict(env_cfg), num_envs=episodes, device=device, seed=seed)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(int(env_cfg["episode_steps"]), policy=policy, break_when_any_done=False, auto_cast_to_device=True)
    rollout = rollout.to("cpu")
    return ({"episode": list(range(episodes)), "view": ["real"] * episodes, **episode_columns(rollout, env.n_agents)},
            {"view": ["real"] * (rollout.batch_size[1] + 1), **step_columns(rollout, env.n_agents)})


def write_table(path: Path, columns: Mapping[str, list], labels: Mapping[str, Any]) -> Path:
    """``columns`` (equal lengths) and the constant ``labels`` as a CSV file, as ``collect`` writes one."""
    n = len(next(iter(columns.values())))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([*columns, *labels])
        for i in range(n):
            w.writerow([f"{v[i]:.6g}" if isinstance(v[i], float) else v[i] for v in columns.values()] + list(labels.values()))
    return path


# ----------------------------------------------------------------------------- runner


def run_experiment(
    run_dir: str | Path,
    *,
    algorithm: str = "mappo",
    task: str = "pomdp",
    seed: int = 0,
    model: str = "mlp",
    critic_model: str | None = None,
    device: str = "cpu",
    experiment_overrides: Mapping[str, Any] | None = None,
    algorithm_overrides: Mapping[str, Any] | None = None,
    env_overrides: Mapping[str, Any] | None = None,
    model_overrides: Mapping[str, Any] | None = None,
    critic_model_overrides: Mapping[str, Any] | None = None,
    test_episodes: int = TEST_EPISODES,
) -> dict[str, float]:
    """Run one BenchMARL experiment on the uavbs task and write ``run_dir`` (see the module
    docstring). ``algorithm``: a key of ``benchmarl.algorithms.algorithm_config_registry``
    (discrete-action ones); ``model``: the policy's, a key of ``benchmarl.models.model_config_registry``
    or ``commnet`` (:mod:`uavmarl.integrations.benchmarl_commnet`); ``critic_model``: the critic's
    (None: ``model``); ``experiment_overrides``: fields of BenchMARL's ``ExperimentConfig`` over
    :data:`uavmarl.integrations.benchmarl_config.RUN_DEFAULTS`; ``algorithm_overrides``: fields of the algorithm's config;
    ``model_overrides``: fields of the policy model's config (and of the critic's when it is the same
    model and ``critic_model_overrides`` is None); ``env_overrides``: keys
    of ``configs/env/pomdp.yaml``. ``max_n_frames`` must be a multiple
    of ``evaluation_interval``, so that the last iteration is evaluated. At the end the greedy
    policy plays the validation worlds of this project's trainer (``final_eval_envs`` worlds of
    ``final_eval_seed``, ``configs/trainer/quick.yaml``), logged as ``final/*`` (the objective of
    tuning, as for the paper's methods), and ``test_episodes`` test worlds (:func:`test_tables`)
    into ``episodes.csv`` and ``steps.csv``, so that ``scripts/results.py collect`` keeps the run
    beside the paper's methods; ``provenance.yaml`` records the commit and every package of the
    venv. Returns the last ``eval/*`` and the ``final/*`` metrics."""
    from benchmarl.experiment import Experiment

    critic_model = model if critic_model is None else critic_model
    if critic_model_overrides is None:
        critic_model_overrides = model_overrides if critic_model == model else {}
    if task.upper() not in UAVBSTask.__members__:
        raise ValueError(f"task must be one of {[t.lower() for t in UAVBSTask.__members__]}, got {task!r}")
    run_dir = Path(run_dir)
    task_obj = UAVBSTask[task.upper()].get_from_yaml()
    if env_overrides:
        task_obj.config["env_overrides"].update(env_overrides)
    env_cfg = task_obj.env_config()  # checks the env overrides before any work
    c = configs(algorithm, model, critic_model, device, run_dir, experiment_overrides=experiment_overrides,
                algorithm_overrides=algorithm_overrides, model_overrides=model_overrides,
                critic_model_overrides=critic_model_overrides)
    config = record(c, algorithm=algorithm, model=model, critic_model=critic_model, seed=seed, device=device,
                    env_cfg=env_cfg, task=task, task_config=task_obj.config)
    T, M, frames = int(env_cfg["episode_steps"]), int(env_cfg["n_agents"]), c.frames
    (run_dir / "benchmarl").mkdir(parents=True, exist_ok=True)
    OmegaConf.save(OmegaConf.create(config), RunDir(run_dir).config)
    write_provenance(run_dir, packages=tuple(sorted({d.metadata["Name"] for d in metadata.distributions()})))
    metrics_path = RunDir(run_dir).metrics
    if metrics_path.exists():
        metrics_path.unlink()  # a fresh run in this directory
    callback = MetricsCallback(metrics_path, M, T)
    experiment = Experiment(task=task_obj, algorithm_config=c.algorithm, model_config=c.model, seed=int(seed),
                            config=c.experiment, critic_model_config=c.critic, callbacks=[callback])
    experiment.run()
    trainer = OmegaConf.load(CONFIG_DIR / "trainer" / "quick.yaml")
    validation, _ = test_tables(experiment.policy, env_cfg, episodes=int(trainer.final_eval_envs),
                                seed=int(trainer.final_eval_seed), device=device)
    final = {f"final/{k}": sum(v) / len(v) for k, v in validation.items() if k not in ("episode", "view")}
    callback._write([(frames // T, k, v) for k, v in final.items()])
    episodes, steps = test_tables(experiment.policy, env_cfg, episodes=test_episodes, device=device)
    labels = {"policy": "trained", "env": scenario_name(env_cfg), "method": config["method"]["name"], "seed": int(seed),
              "actor": algorithm, "learns": True, "worlds_seed": TEST_SEED, "checkpoint_episodes": frames // T}
    write_table(RunDir(run_dir).episodes, episodes, labels)
    write_table(RunDir(run_dir).steps, steps, labels)
    return {**callback.last_eval, **final}
