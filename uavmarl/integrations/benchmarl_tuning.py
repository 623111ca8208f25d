"""Equal tuning of BenchMARL's algorithms on the UAV-BS world: an Optuna study per algorithm with
the budget Proposed's study had (``results/tuning/optuna.db``, docs/decisions.md "Equal tuning": 10
trials of the quick budget at decision seed 200, the shipped defaults as the first trial, then TPE
with 8 start-up trials, the defaults among them: 7 random draws and 2 TPE trials), whose objective is the
greedy return on the validation worlds (``final/return``: ``trainer.final_eval_envs`` worlds of
``trainer.final_eval_seed``), never the test worlds.

The search space of an algorithm is ``configs/benchmarl/hparams/<algorithm>.yaml``: ``n_trials``,
``sampler`` (``seed``, ``n_startup_trials``), ``fixed`` (settings of every trial) and ``params``, each
``{choice: [...]}``, ``{log: [low, high]}`` or ``{interval: [low, high]}``, keyed ``experiment.<field>``
(BenchMARL's ``ExperimentConfig``), ``algorithm.<field>`` (the algorithm's config) or ``model.width``
(the units of both hidden layers of the policy's and the critic's MLP). Every default must lie in
the space, so that a study is never worse on its objective than the defaults it starts from.

The study lives in an Optuna storage file (``results/tuning/optuna.db``, beside the paper's methods'
studies, named ``benchmarl_<algorithm>``; ``scripts/results.py studies`` prints it); each trial is a
run directory ``<out>/<trial number>`` (:func:`uavmarl.integrations.benchmarl.run_experiment`).

Resume is exact: the sampler of the trial that follows ``k`` finished trials is seeded
``sampler.seed + k``, so what it draws depends only on the finished trials. A study that stops
(killed, out of time) goes on from its finished trials when started again; a trial that a stopped
process left running is marked failed and its configuration runs again (the same ``k``, the same
draw). One process per study: a trial still running in a live process on this host is refused.

A finished study is frozen (:func:`freeze`) into ``configs/benchmarl/tuned/<algorithm>.yaml``: its
best trial's values, which :func:`tuned` turns into a run's overrides, for the algorithm itself or
for a sibling (IPPO from MAPPO's, VDN and IQL from QMIX's), whose config may lack a searched field.
"""
from __future__ import annotations

import os
import socket
import time
import warnings
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from uavmarl.integrations.benchmarl import run_experiment
from uavmarl.integrations.benchmarl_config import RUN_DEFAULTS
from uavmarl.schema import CONFIG_DIR
from uavmarl.studies import storage_url, study_names

SPACE_DIR = CONFIG_DIR / "benchmarl" / "hparams"
TUNED_DIR = CONFIG_DIR / "benchmarl" / "tuned"
KINDS = ("choice", "log", "interval")
SECTIONS = ("experiment", "algorithm", "model")


def load_space(algorithm: str, path: Path | None = None) -> dict[str, Any]:
    """The checked search space of ``algorithm`` (``path`` or ``configs/benchmarl/hparams/<algorithm>.yaml``);
    ``ValueError`` naming the key that is wrong."""
    path = Path(path) if path is not None else SPACE_DIR / f"{algorithm}.yaml"
    if not path.is_file():
        raise ValueError(f"no search space for {algorithm!r}: {path} does not exist")
    space = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    unknown = sorted(set(space) - {"n_trials", "sampler", "fixed", "params"})
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {unknown}")
    if not isinstance(space.get("n_trials"), int) or space["n_trials"] < 1:
        raise ValueError(f"{path}: n_trials must be a positive integer, got {space.get('n_trials')!r}")
    for name in {**space.get("fixed", {}), **space.get("params", {})}:
        section, _, field = name.partition(".")
        if section not in SECTIONS or not field or (section == "model" and field != "width"):
            raise ValueError(f"{path}: {name!r} must be experiment.<field>, algorithm.<field> or model.width")
    for name, spec in space.get("params", {}).items():
        if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in KINDS:
            raise ValueError(f"{path}: params.{name} must be one of {{choice: [...]}}, {{log: [low, high]}}, "
                             f"{{interval: [low, high]}}, got {spec!r}")
        kind, values = next(iter(spec.items()))
        if kind != "choice" and (len(values) != 2 or not values[0] < values[1] or (kind == "log" and values[0] <= 0)):
            raise ValueError(f"{path}: params.{name}: {kind} needs [low, high] with 0 < low < high, got {values!r}")
    return space


def overrides(values: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Flat ``section.field`` values as ``run_experiment``'s experiment, algorithm and model overrides."""
    out: dict[str, dict[str, Any]] = {s: {} for s in SECTIONS}
    for name, value in values.items():
        section, _, field = name.partition(".")
        out[section].update({"num_cells": [int(value)] * 2} if name == "model.width" else {field: value})
    return out


def defaults(algorithm: str, space: dict[str, Any]) -> dict[str, Any]:
    """BenchMARL's default of every searched key (its ``ExperimentConfig`` under this project's
    :data:`RUN_DEFAULTS`); ``ValueError`` if one lies outside the space."""
    from benchmarl.algorithms import algorithm_config_registry
    from benchmarl.experiment import ExperimentConfig
    from benchmarl.models import MlpConfig

    configs = {"experiment": ExperimentConfig.get_from_yaml(), "algorithm": algorithm_config_registry[algorithm].get_from_yaml()}
    out = {}
    for name, spec in space["params"].items():
        section, _, field = name.partition(".")
        if name == "model.width":
            value = MlpConfig.get_from_yaml().num_cells[0]
        else:
            value = RUN_DEFAULTS[field] if section == "experiment" and field in RUN_DEFAULTS else getattr(configs[section], field)
        kind, values = next(iter(spec.items()))
        inside = value in values if kind == "choice" else values[0] <= value <= values[1]
        if not inside:
            raise ValueError(f"params.{name}: the default {value!r} lies outside {spec}; the space must hold every default")
        out[name] = value
    return out


def suggest(trial, params: dict[str, Any]) -> dict[str, Any]:
    """One value per searched key from an Optuna ``trial``."""
    out = {}
    for name, spec in params.items():
        kind, values = next(iter(spec.items()))
        if kind == "choice":
            out[name] = trial.suggest_categorical(name, values)
        else:
            out[name] = trial.suggest_float(name, values[0], values[1], log=kind == "log")
    return out


def tune(algorithm: str, storage: Path, out: Path, *, task: str = "pomdp", seed: int = 0, space_path: Path | None = None,
         trials: int | None = None, experiment_overrides: dict[str, Any] | None = None, log=print) -> Any:
    """Run ``algorithm``'s study up to its ``n_trials`` finished trials (or ``trials``) and return it
    (module docstring); ``experiment_overrides`` go over the space's ``fixed`` settings and the
    trial's values (a smaller world or budget for a test)."""
    import optuna

    space = load_space(algorithm, space_path)
    first = defaults(algorithm, space)
    study = optuna.create_study(study_name=f"benchmarl_{algorithm}", storage=storage_url(storage, exists=False),
                                direction="maximize", load_if_exists=True)
    release_stale(study, log)
    states = [t.state for t in study.trials]
    if optuna.trial.TrialState.COMPLETE not in states and optuna.trial.TrialState.WAITING not in states:
        with warnings.catch_warnings():  # enqueue_trial is "experimental" in optuna 2.10, and what it does is all we need
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            study.enqueue_trial(first)
    fixed = space.get("fixed", {})

    def objective(trial) -> float:
        trial.set_user_attr("host", socket.gethostname())
        trial.set_user_attr("pid", os.getpid())
        values = {**fixed, **suggest(trial, space["params"])}
        o = overrides(values)
        tic = time.perf_counter()
        final = run_experiment(Path(out) / str(trial.number), algorithm=algorithm, task=task, seed=seed,
                               experiment_overrides={**o["experiment"], **(experiment_overrides or {})},
                               algorithm_overrides=o["algorithm"], model_overrides=o["model"])
        log(f"trial {trial.number}: final/return {final['final/return']:.1f} in {(time.perf_counter() - tic) / 60:.1f} min; "
            + " ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in values.items()))
        return float(final["final/return"])

    target = trials if trials is not None else space["n_trials"]
    sampler = dict(space.get("sampler", {}))
    while (done := len(study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)))) < target:
        study.sampler = optuna.samplers.TPESampler(**{**sampler, "seed": sampler.get("seed", 0) + done})
        study.optimize(objective, n_trials=1)
    return study


def release_stale(study, log=print) -> None:
    """Mark failed each trial of ``study`` left running by a process that is gone (module
    docstring); ``ValueError`` if one is running in a live process on this host."""
    import optuna

    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        pid, host = t.user_attrs.get("pid"), t.user_attrs.get("host")
        if host == socket.gethostname() and pid is not None and _alive(pid):
            raise ValueError(f"trial {t.number} of {study.study_name} is running in process {pid}; "
                             "one process per study")
        study._storage.set_trial_state(t._trial_id, optuna.trial.TrialState.FAIL)
        log(f"trial {t.number} of {study.study_name} was left running by a stopped process: marked failed, "
            "its configuration runs again")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        pass
    return True


def freeze(algorithm: str, storage: Path, path: Path | None = None, *, space_path: Path | None = None) -> Path:
    """Write the best finished trial of ``algorithm``'s study in ``storage`` to ``path`` (default
    ``configs/benchmarl/tuned/<algorithm>.yaml``): ``study``, ``trial``, ``value``, ``finished``
    (trials) and ``params`` (flat ``section.field`` values, as the search space names them);
    ``ValueError`` if the study has no finished trial or fewer than the space's ``n_trials``."""
    import optuna

    name = f"benchmarl_{algorithm}"
    study_names(storage, [name])
    study = optuna.load_study(study_name=name, storage=storage_url(storage))
    finished = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    wanted = load_space(algorithm, space_path)["n_trials"]
    if len(finished) < wanted:
        raise ValueError(f"{study.study_name}: {len(finished)} of {wanted} trials finished; run the study to its end first")
    best = study.best_trial
    path = Path(path) if path is not None else TUNED_DIR / f"{algorithm}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(OmegaConf.create({"study": study.study_name, "trial": best.number, "value": float(best.value),
                                     "finished": len(finished), "params": dict(best.params)}), path)
    return path


def tuned(algorithm: str, path: Path, log=print) -> dict[str, dict[str, Any]]:
    """The experiment, algorithm and model overrides of the frozen ``path`` for ``algorithm``;
    an ``algorithm.<field>`` that ``algorithm``'s config lacks (a sibling's mixer, say) is left
    out and named through ``log``; ``ValueError`` for a missing file or one without ``params``."""
    import dataclasses

    from benchmarl.algorithms import algorithm_config_registry

    if not Path(path).is_file():
        raise ValueError(f"{path}: no such frozen study (configs/benchmarl/tuned/ has {sorted(p.name for p in TUNED_DIR.glob('*.yaml'))})")
    frozen = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    if not isinstance(frozen, dict) or not isinstance(frozen.get("params"), dict):
        raise ValueError(f"{path}: a frozen study needs params: {{section.field: value}}")
    if algorithm not in algorithm_config_registry:
        raise ValueError(f"algorithm must be one of {sorted(algorithm_config_registry)}, got {algorithm!r}")
    fields = {f.name for f in dataclasses.fields(algorithm_config_registry[algorithm])}
    values = dict(frozen["params"])
    for name in sorted(values):
        section, _, field = name.partition(".")
        if section == "algorithm" and field not in fields:
            log(f"{path}: {name} is not a field of {algorithm}'s config; left out")
            del values[name]
    return overrides(values)
