"""The run's loggers: metrics.csv beside each TorchRL logger of the ``logger`` config group
(tensorboard, csv, and wandb offline and mlflow on a local SQLite store where installed), each
resumed at a checkpoint's step without logging a step twice where the logger can drop points; a
tiny training run with ``logger=csv`` whose run directory the report reads.
"""
from __future__ import annotations

import csv
import importlib.util
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from repo import REPO
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from uavmarl.evaluation.runs import load_run
from uavmarl.training import train
from uavmarl.training.logger import BACKENDS, RunLogger, cut_csv

NAMES = ("train/return", "eval/support_rate")
FIRST, RESUMED = (0, 8, 16, 24), (16, 24, 32)  # the crash came after step 24, the checkpoint was at 8
CHECKPOINT_STEP = 8


def value(name: str, step: int, segment: int) -> float:
    return 100 * segment + step + len(name) / 100


def log_with_a_resume(run_dir: Path, backend: str, **options) -> None:
    """Steps FIRST, then a resume from CHECKPOINT_STEP logging RESUMED (new values)."""
    cfg = OmegaConf.create({"backend": backend, **options})
    for segment, (steps, resume) in enumerate(((FIRST, None), (RESUMED, CHECKPOINT_STEP))):
        logger = RunLogger(run_dir, cfg, resume_step=resume)
        for step in steps:
            logger.log({n: value(n, step, segment) for n in NAMES}, step=step)
        logger.close()


def expected(name: str) -> dict[int, float]:
    """Each step once: the first segment up to the checkpoint, the resumed one after it."""
    out = {s: value(name, s, 0) for s in FIRST if s <= CHECKPOINT_STEP}
    out.update({s: value(name, s, 1) for s in RESUMED})
    return out


def check_metrics_csv(run_dir: Path) -> None:
    with open(run_dir / "metrics.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["step", "name", "value"]
    keys = [(int(s), n) for s, n, _ in rows[1:]]
    assert len(keys) == len(set(keys))  # no step twice
    (run_dir / "config.yaml").write_text("seed: 0\nenv: {name: pomdp}\nmethod: {name: proposed}\n")
    run = load_run(run_dir)  # what the report reads, whatever logger ran
    for n in NAMES:
        assert run.metrics[n] == pytest.approx(expected(n), rel=1e-5)


@pytest.mark.parametrize("backend", ["tensorboard", "csv"])
def test_resume_logs_no_step_twice(tmp_path, backend):
    log_with_a_resume(tmp_path, backend)
    check_metrics_csv(tmp_path)
    if backend == "tensorboard":
        acc = EventAccumulator(str(tmp_path / "tb"), size_guidance={"scalars": 0})
        acc.Reload()
        for n in NAMES:
            assert {e.step: e.value for e in acc.Scalars(n)} == pytest.approx(expected(n), rel=1e-5)
            assert len(acc.Scalars(n)) == len(expected(n))  # the purged events are gone
        assert not (tmp_path / "csv").exists()
    else:
        for n in NAMES:
            with open(tmp_path / "csv" / "scalars" / f"{n}.csv", newline="") as f:
                rows = [(int(s), float(v)) for s, v in csv.reader(f)]
            assert [s for s, _ in rows] == sorted(expected(n)) and dict(rows) == pytest.approx(expected(n), rel=1e-5)
        assert not (tmp_path / "tb").exists()


@pytest.mark.skipif(importlib.util.find_spec("wandb") is None, reason='wandb is not installed (pip install -e ".[wandb]")')
def test_wandb_offline_run_in_the_run_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("WANDB_SILENT", "true")
    monkeypatch.setenv("WANDB_MODE", "offline")  # restored afterwards: WandbLogger sets it for the whole process
    log_with_a_resume(tmp_path, "wandb", project="uavmarl-test", offline=True)
    check_metrics_csv(tmp_path)
    runs = sorted((tmp_path / "wandb").glob("offline-run-*"))
    assert len(runs) == 2  # the run and its resumption, each with its history file
    assert all(any(r.glob("*.wandb")) and (r / "files").is_dir() for r in runs)


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("mlflow") is None, reason='mlflow is not installed (pip install -e ".[mlflow]")')
def test_mlflow_local_store_in_the_run_dir(tmp_path):
    from mlflow.tracking import MlflowClient

    log_with_a_resume(tmp_path, "mlflow", experiment="uavmarl-test")
    check_metrics_csv(tmp_path)
    client = MlflowClient(f"sqlite:///{(tmp_path / 'mlflow.db').resolve()}")
    experiment = client.get_experiment_by_name("uavmarl-test")
    runs = sorted(client.search_runs([experiment.experiment_id]), key=lambda r: r.info.start_time)
    assert len(runs) == 2 and all(r.info.status == "FINISHED" for r in runs)
    for run, (steps, segment) in zip(runs, ((FIRST, 0), (RESUMED, 1))):
        for n in NAMES:
            history = {m.step: m.value for m in client.get_metric_history(run.info.run_id, n)}
            assert history == pytest.approx({s: value(n, s, segment) for s in steps}, rel=1e-5)


def test_unknown_backend_and_cut_rows(tmp_path):
    with pytest.raises(ValueError, match=r"logger.backend must be one of \['tensorboard', 'csv', 'wandb', 'mlflow'\]"):
        RunLogger(tmp_path, OmegaConf.create({"backend": "stdout"}))
    presets = {p.stem: OmegaConf.load(p).backend for p in (REPO / "configs" / "logger").glob("*.yaml")}
    assert presets == {b: b for b in BACKENDS}  # one preset per backend, named after it
    path = tmp_path / "m.csv"
    path.write_text("step,name,value\n0,a,1\n8,a,2\n16,a,3\n16,a\nxx,a,4\n")  # a line cut short, garbage
    cut_csv(path, 8)
    assert path.read_text().splitlines() == ["step,name,value", "0,a,1", "8,a,2"]


def test_training_with_the_csv_logger_writes_both_copies(tmp_path):
    tiny = ["num_envs=2", "trainer.episodes=4", "trainer.updates_per_batch=1", "trainer.batch_size=8",
            "trainer.buffer_size=100", "trainer.warmup_episodes=0", "trainer.eval_every=1", "trainer.eval_envs=2",
            "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1", "env.n_ues=5",
            "env.n_agents=3", "env.n_nonagents=1", "env.episode_steps=5"]
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        cfg = compose("config", overrides=[*tiny, "method=comp1", "logger=csv"])
    train(cfg, tmp_path / "run")
    run = load_run(tmp_path / "run")
    assert not (tmp_path / "run" / "tb").exists() and run.trained == 4
    for name, series in run.metrics.items():  # the same scalars, at the same steps, in both
        with open(tmp_path / "run" / "csv" / "scalars" / f"{name}.csv", newline="") as f:
            logged = {int(s): float(v) for s, v in csv.reader(f)}
        assert logged == pytest.approx(series, rel=1e-5), name
