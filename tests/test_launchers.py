"""Sweeps through the cluster launchers: the presets in configs/hydra/launcher/ compose to one CPU or
one GPU per run, and a tiny two-run sweep through submitit (local executor) and through a local Ray
instance lands in the same directory layout as the basic launcher's, which scripts/results.py collect reads
and its report shows.

The tiny sweep is Random and Comp1, 4 episodes each (2 iterations of 2 worlds), on a 3-agent world of
5 steps; its sizes are a trainer and an env config written beside the test (``-cd``), so that the
run directories keep short names (``env=tiny,method=comp1,num_envs=2,trainer=tiny``).
"""
from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from repo import REPO

from uavmarl.evaluation import report

pytestmark = pytest.mark.slow  # whole sweeps and studies: the full suite only

METHODS = ("random", "comp1")
TINY_TRAINER = """defaults: [quick, _self_]
name: tiny
episodes: 4
updates_per_batch: 1
batch_size: 8
buffer_size: 100
warmup_episodes: 0
eval_every: 1
eval_envs: 2
checkpoint_every: 1
num_threads: 1
progress: false
"""
TINY_ENV = """defaults: [pomdp, _self_]
name: tiny
n_ues: 5
n_agents: 3
n_nonagents: 1
episode_steps: 5
"""
RUN_FILES = ("config.yaml", "metrics.csv", "checkpoints/last.pt", ".hydra/overrides.yaml")

has_submitit = importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is not None
has_ray = importlib.util.find_spec("hydra_plugins.hydra_ray_launcher") is not None
needs_submitit = pytest.mark.skipif(not has_submitit, reason='hydra-submitit-launcher is not installed (pip install -e ".[slurm]")')
needs_ray = pytest.mark.skipif(not has_ray, reason='hydra-ray-launcher is not installed (pip install -e ".[ray]")')


@pytest.fixture(scope="module")
def tiny_configs(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("configs")
    for group, text in (("trainer", TINY_TRAINER), ("env", TINY_ENV)):
        (root / group).mkdir()
        (root / group / "tiny.yaml").write_text(text)
    return root


def sweep(configs: Path, out: Path, *launcher: str) -> Path:
    """``scripts/train.py -m`` of the tiny sweep into ``out`` with the given launcher overrides."""
    cmd = [sys.executable, str(REPO / "scripts" / "train.py"), "-m", "-cd", str(configs), *launcher,
           f"hydra.sweep.dir={out}", f"method={','.join(METHODS)}", "trainer=tiny", "env=tiny", "num_envs=2"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    # a generous limit: starting a local Ray instance beside a busy machine's other work takes minutes
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900, cwd=out.parent, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out


def layout(sweep_dir: Path) -> dict[str, set[str]]:
    """Each run directory of a sweep (by name) and which of the run files it holds."""
    runs = sorted(p.parent for p in sweep_dir.glob("*/config.yaml"))
    return {r.name: {f for f in RUN_FILES if (r / f).is_file()} for r in runs}


@pytest.fixture(scope="module")
def basic_layout(tiny_configs, tmp_path_factory) -> dict[str, set[str]]:
    """The layout of the same sweep through Hydra's basic (sequential, in-process) launcher."""
    return layout(sweep(tiny_configs, tmp_path_factory.mktemp("basic") / "sweep"))


def check_sweep(sweep_dir: Path, basic: dict[str, set[str]]) -> None:
    got = layout(sweep_dir)
    assert got == basic
    assert set(got) == {f"env=tiny,method={m},num_envs=2,trainer=tiny" for m in METHODS}
    assert all(files == set(RUN_FILES) for files in got.values())
    results = sweep_dir.parent / "results"
    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "collect", str(sweep_dir), str(results),
                           "--episodes", "2"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "left out" not in proc.stderr  # every run trained to its end, found and evaluated
    text = report.write_report([results], sweep_dir.parent / "report", reps=100).read_text()
    for label in ("Random", "Comp1"):
        assert re.search(rf"\| `env=tiny,method={label.lower()},num_envs=2,trainer=tiny` \| {label.lower()} \| 0 \|", text), label


def launcher_config(preset: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[f"hydra/launcher={preset}"], return_hydra_config=True).hydra.launcher


@needs_submitit
def test_slurm_presets_ask_for_one_cpu_or_one_gpu_per_run():
    cpu, gpu = launcher_config("slurm_cpu"), launcher_config("slurm_gpu")
    for cfg in (cpu, gpu):
        assert cfg._target_.endswith("submitit_launcher.SlurmLauncher")
        assert cfg.nodes == 1 and cfg.tasks_per_node == 1 and cfg.submitit_folder.endswith("/.submitit/%j")
    assert cpu.cpus_per_task == 1 and cpu.gpus_per_node is None
    assert gpu.cpus_per_task == 2 and gpu.gpus_per_node == 1 and gpu.timeout_min == cpu.timeout_min


@needs_ray
def test_ray_presets_ask_for_one_cpu_or_one_gpu_per_run():
    cpu, gpu = launcher_config("ray_cpu"), launcher_config("ray_gpu")
    for cfg in (cpu, gpu):
        assert cfg._target_.endswith("ray_launcher.RayLauncher") and cfg.ray.init.address is None
    assert dict(cpu.ray.remote) == {"num_cpus": 1}
    assert dict(gpu.ray.remote) == {"num_cpus": 2, "num_gpus": 1}


@needs_submitit
def test_submitit_local_sweep_lands_like_a_local_sweep_and_reports(tiny_configs, basic_layout, tmp_path):
    out = sweep(tiny_configs, tmp_path / "sweep", "hydra/launcher=submitit_local", "hydra.launcher.cpus_per_task=1")
    assert (out / ".submitit").is_dir()  # the jobs went through submitit
    check_sweep(out, basic_layout)


@needs_ray
def test_ray_sweep_on_a_local_ray_instance_lands_like_a_local_sweep_and_reports(tiny_configs, basic_layout, tmp_path):
    out = sweep(tiny_configs, tmp_path / "sweep", "hydra/launcher=ray_cpu")
    check_sweep(out, basic_layout)
