"""The tuning study: ``+hparams=<method>`` runs an Optuna study through Hydra's sweeper whose
objective is each trial's greedy return on the held-out worlds (``final/return``)."""
from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from repo import REPO

pytestmark = pytest.mark.slow  # whole sweeps and studies: the full suite only

pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
optuna = pytest.importorskip("optuna")

TINY = ["trainer.episodes=8", "num_envs=4", "trainer.warmup_episodes=4",
        "trainer.eval_envs=2", "trainer.final_eval_envs=6", "env.episode_steps=5", "trainer.progress=false",
        "trainer.num_threads=1"]


def final_return(run_dir: Path) -> float:
    with open(run_dir / "metrics.csv", newline="") as f:
        return next(float(v) for _, n, v in list(csv.reader(f))[1:] if n == "final/return")


@pytest.mark.parametrize("method", ["proposed", "comp1"])
def test_optuna_study_maximises_the_held_out_return(tmp_path, method):
    """A study started from the method's defaults (``scripts/results.py start-study``) runs them as its
    first trial, then the sampler's; the best is the trial of the highest held-out return, and the
    study is kept in its storage file."""
    start = subprocess.run([sys.executable, "scripts/results.py", "start-study", str(tmp_path / "optuna.db"), method],
                           cwd=REPO, capture_output=True, text=True)
    assert start.returncode == 0, start.stderr
    defaults = dict(kv.split("=", 1) for kv in start.stdout.split("first trial: ")[1].split())
    cmd = [sys.executable, "scripts/train.py", "-m", f"method={method}", f"+hparams={method}",
           "hydra.sweeper.n_trials=2", "hydra.sweeper.sampler.n_startup_trials=2", f"hydra.sweep.dir={tmp_path}",
           f"hydra.sweeper.storage=sqlite:///{tmp_path}/optuna.db", *TINY]
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = yaml.safe_load((tmp_path / "optimization_results.yaml").read_text())
    trials = [final_return(tmp_path / str(i)) for i in range(2)]
    assert results["best_value"] == pytest.approx(max(trials), rel=1e-4)
    searched = set(results["best_params"])
    assert {"method.gamma", "method.lr", "trainer.updates_per_batch", "trainer.batch_size", "method.reward"} <= searched
    # each trial ran with the values the sweeper drew, recorded in its composed config
    best = yaml.safe_load((tmp_path / str(trials.index(max(trials))) / "config.yaml").read_text())
    assert best["method"]["gamma"] == results["best_params"]["method.gamma"]
    assert best["trainer"]["batch_size"] == results["best_params"]["trainer.batch_size"]
    first = yaml.safe_load((tmp_path / "0" / "config.yaml").read_text())
    for key, value in defaults.items():
        group, name = key.split(".", 1)
        node = first[group]
        for part in name.split("."):
            node = node[part]
        assert str(node) == value, key
    # the study is kept in its storage file, under the method's name, trial for trial
    study = optuna.load_study(study_name=method, storage=f"sqlite:///{tmp_path}/optuna.db")
    assert [t.value for t in study.trials] == pytest.approx(trials, rel=1e-4)


def test_studies_table_lists_each_study_trial_by_trial(tmp_path):
    """``scripts/results.py studies`` prints a table per study: its finished trials in order, with their
    values and parameters, the best in bold; a failed trial is left out, a study with none finished says so."""
    from uavmarl import tuning as studies

    storage = f"sqlite:///{tmp_path}/optuna.db"
    values = {"proposed": [900.0, 950.0, None, 925.0], "comp1": [800.0, 780.0]}
    for name, vals in values.items():
        study = optuna.create_study(study_name=name, storage=storage, direction="maximize")
        for v in vals:
            trial = study.ask({"method.gamma": optuna.distributions.CategoricalDistribution([0.5, 0.8]),
                               "trainer.batch_size": optuna.distributions.CategoricalDistribution([128, 256])})
            assert trial.params  # drawn
            if v is None:
                study.tell(trial, state=optuna.trial.TrialState.FAIL)
            else:
                study.tell(trial, v)
    started = optuna.create_study(study_name="comp2", storage=storage, direction="maximize")
    started.ask({"method.gamma": optuna.distributions.CategoricalDistribution([0.5, 0.8])})  # running, not finished
    found = studies.trials(tmp_path / "optuna.db")
    assert list(found) == ["comp1", "comp2", "proposed"] and found["comp2"].empty
    assert found["proposed"]["number"].tolist() == [0, 1, 3]
    assert found["proposed"]["value"].tolist() == [900.0, 950.0, 925.0]
    best = optuna.load_study(study_name="proposed", storage=storage).best_trial.params
    assert studies.best_params(tmp_path / "optuna.db", "proposed") == best
    out = subprocess.run([sys.executable, "scripts/results.py", "studies", str(tmp_path / "optuna.db")],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "#### proposed: 3 trials, best 950.0 (trial 1)" in out.stdout and "#### comp2: no trial finished yet" in out.stdout
    assert "| trial | validation return | minutes | gamma | batch_size |" in out.stdout
    took = found["proposed"]["minutes"][1]
    assert 0 <= took < 1 and f"| **1** | **950.0** | **{took:.1f}** | **{best['method.gamma']}** | **{best['trainer.batch_size']}** |" in out.stdout
    alone = subprocess.run([sys.executable, "scripts/results.py", "studies", str(tmp_path / "optuna.db"), "--only", "comp1"],
                           cwd=REPO, capture_output=True, text=True)
    assert alone.returncode == 0 and "#### comp1: 2 trials" in alone.stdout and "proposed" not in alone.stdout
    with pytest.raises(ValueError, match=r"no study \['qmix'\] \(studies there: \['comp1', 'comp2', 'proposed'\]\)"):
        studies.trials(tmp_path / "optuna.db", ["qmix"])
    missing = subprocess.run([sys.executable, "scripts/results.py", "studies", str(tmp_path / "none.db")],
                             cwd=REPO, capture_output=True, text=True)
    assert missing.returncode == 2 and "no such Optuna storage file" in missing.stderr


STUDIES = REPO / "results" / "tuning" / "optuna.db"
FROZEN = sorted((REPO / "configs" / "experiment").glob("tuned_*.yaml"))


@pytest.mark.parametrize("path", FROZEN, ids=[p.stem for p in FROZEN])
def test_frozen_config_is_its_studys_best_trial(path):
    """``+experiment=tuned_<method>`` composes the method with the parameters of the best trial of its
    study in ``results/tuning/optuna.db``, every one of them, and validates like any run's config."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from uavmarl import tuning as studies
    from uavmarl.training.config import validate_train_config  # registers the schema the configs name

    method = path.stem.removeprefix("tuned_")
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        cfg = compose("config", overrides=[f"+experiment={path.stem}"])
    validate_train_config(cfg)
    assert cfg.method.name == f"{method}_tuned"
    best = studies.best_params(STUDIES, method)
    assert best, f"no finished trial in the {method} study"
    for key, value in best.items():
        expected = pytest.approx(value, rel=1e-6) if isinstance(value, float) else value
        assert OmegaConf.select(cfg, key) == expected, key


def test_every_study_has_a_frozen_config():
    """Each study of the paper's methods has its ``configs/experiment/tuned_<method>.yaml``; each
    BenchMARL study (``benchmarl_<algorithm>``) that has its ``n_trials`` finished trials has
    ``configs/benchmarl/tuned/<algorithm>.yaml`` holding its best trial, and one still running has none."""
    if not STUDIES.exists():
        pytest.skip("no tuning study kept")
    from uavmarl import tuning as studies

    found = studies.trials(STUDIES)
    ours = sorted(n for n in found if not n.startswith("benchmarl_"))
    assert ours == sorted(p.stem.removeprefix("tuned_") for p in FROZEN)
    for name in sorted(set(found) - set(ours)):
        algorithm = name.removeprefix("benchmarl_")
        wanted = yaml.safe_load((REPO / "configs" / "benchmarl" / "hparams" / f"{algorithm}.yaml").read_text())["n_trials"]
        frozen = REPO / "configs" / "benchmarl" / "tuned" / f"{algorithm}.yaml"
        frame = found[name]
        if len(frame) < wanted:
            assert not frozen.exists(), f"{frozen}: its study has {len(frame)} of {wanted} trials"
            continue
        best = frame.loc[frame["value"].idxmax()]
        held = yaml.safe_load(frozen.read_text())
        assert (held["study"], held["trial"], held["finished"]) == (name, int(best["number"]), len(frame))
        assert held["value"] == pytest.approx(best["value"], rel=1e-6)
        assert held["params"] == pytest.approx(best.drop(["number", "value", "minutes"]).to_dict(), rel=1e-6)
