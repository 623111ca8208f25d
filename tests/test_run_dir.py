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
