"""The run directory's layout (uavmarl.run_dir): every file named once, runs found one way."""
from __future__ import annotations

from uavmarl.run_dir import RunDir, find


def make(root, *files):
    for f in files:
        (root / f).parent.mkdir(parents=True, exist_ok=True)
        (root / f).write_text("x")


def test_a_checkpoint_file_belongs_to_its_run(tmp_path):
    run = RunDir(tmp_path / "run")
    make(run.path, "checkpoints/last.pt", "config.yaml")
    assert RunDir.of(run.last_checkpoint) == run
    assert RunDir.of(tmp_path / "loose.pt") == RunDir(tmp_path)  # a checkpoint outside checkpoints/
    assert RunDir.of(run.path) == run and RunDir.of(str(run.path)).path == run.path
    assert (run.config.name, run.metrics.name, run.provenance.name, run.episodes.name) == RunDir.KEPT + ("episodes.csv",)
    assert run.last_checkpoint.relative_to(run.path).as_posix() == "checkpoints/last.pt"


def test_find_takes_runs_with_a_config_and_metrics_and_started_ones_when_asked(tmp_path):
    make(tmp_path / "a", "config.yaml", "metrics.csv")
    make(tmp_path / "sweep" / "b", "config.yaml", "metrics.csv", ".hydra/config.yaml")
    make(tmp_path / "crashed", ".hydra/overrides.yaml")
    make(tmp_path / "no_metrics", "config.yaml")
    make(tmp_path / "ckpt_only", "checkpoints/last.pt")
    assert find(tmp_path) == [tmp_path / "a", tmp_path / "sweep" / "b"]
    assert find(tmp_path, started=True) == sorted(tmp_path / d for d in ("a", "ckpt_only", "crashed", "no_metrics", "sweep/b"))
    assert find(tmp_path / "a") == [tmp_path / "a"]  # a run directory is found as itself
    assert find(tmp_path / "nothing") == []


def test_remove_if_bare_removes_only_what_hydra_made_and_the_parents_left_empty(tmp_path, monkeypatch):
    from uavmarl.run_dir import remove_if_bare

    monkeypatch.chdir(tmp_path)
    job = tmp_path / "outputs" / "2026-12-25" / "10-00-00"
    (job / ".hydra").mkdir(parents=True)
    (job / "train.log").write_text("")
    assert remove_if_bare(job) and not (tmp_path / "outputs").exists() and tmp_path.exists()
    kept = tmp_path / "outputs" / "day" / "run"
    (kept / ".hydra").mkdir(parents=True)
    (kept / "metrics.csv").write_text("step,name,value\n")  # a run that did some work
    logged = tmp_path / "logged"
    logged.mkdir()
    (logged / "train.log").write_text("something\n")
    assert not remove_if_bare(kept) and kept.exists()
    assert not remove_if_bare(logged) and logged.exists()
    assert not remove_if_bare(tmp_path / "missing")
    sibling = tmp_path / "outputs" / "day" / "other"
    sibling.mkdir()
    assert remove_if_bare(sibling) and kept.exists()  # its parent still holds a run: kept


def test_results_files_take_a_results_folder_or_one_run_and_tell_missing_from_empty(tmp_path):
    import pytest

    from uavmarl.run_dir import results_files

    make(tmp_path / "res", "a_seed0/episodes.csv", "b_seed1/episodes.csv", "b_seed1/steps.csv")
    assert [p.parent.name for p in results_files(tmp_path / "res")] == ["a_seed0", "b_seed1"]
    assert results_files(tmp_path / "res" / "b_seed1") == [tmp_path / "res" / "b_seed1" / "episodes.csv"]
    assert results_files(tmp_path / "res", "steps.csv") == [tmp_path / "res" / "b_seed1" / "steps.csv"]
    with pytest.raises(FileNotFoundError, match="no such folder"):
        results_files(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="no run in this folder holds episodes.csv"):
        results_files(tmp_path / "empty")
