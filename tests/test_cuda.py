"""The GPU path, end to end, where CUDA exists (skipped without it): the batched world, a tiny
training run (collection, replay buffer, updates, evaluation, checkpoint) eager and compiled,
its exact resume on the same device, and the checkpoint's buffer codec on the device."""
from __future__ import annotations

import pytest
import torch
from hydra import compose, initialize_config_dir
from repo import REPO
from tensordict import TensorDict
from test_resume import TINY as RESUME_TINY

import uavmarl.training.loop as loop
from uavmarl.envs import UAVBSEnv
from uavmarl.training import train
from uavmarl.training.buffer_codec import pack, unpack

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")

TINY = ["device=cuda", *RESUME_TINY]  # the exact-resume tests' tiny run, on the GPU


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


def test_a_cuda_rollout_stays_on_the_device_and_matches_the_cpu_worlds_shapes():
    gpu, cpu = UAVBSEnv({}, num_envs=8, device="cuda", seed=0), UAVBSEnv({}, num_envs=8, seed=0)
    ro_gpu, ro_cpu = gpu.rollout(gpu.cfg.episode_steps), cpu.rollout(cpu.cfg.episode_steps)
    for key in ro_gpu.keys(True, True):
        assert ro_gpu.get(key).device.type == "cuda", key
        assert ro_gpu.get(key).shape == ro_cpu.get(key).shape, key
    reward = ro_gpu.get(("next", "agents", "reward"))
    assert torch.isfinite(reward).all() and bool(ro_gpu.get(("next", "done"))[:, -1].all())


@pytest.mark.parametrize("method", ["proposed", "comp1"])
@pytest.mark.parametrize("compiled", [False, True], ids=["eager", "compiled"])
def test_training_on_cuda_runs_end_to_end(tmp_path, method, compiled):
    final = train(compose_cfg(f"method={method}", f"trainer.compile={str(compiled).lower()}"), tmp_path / "run")
    assert all(torch.isfinite(torch.tensor(v)) for k, v in final.items() if k.startswith(("loss/", "final/")))
    ckpt = torch.load(tmp_path / "run" / "checkpoints" / "last.pt", map_location="cpu", weights_only=True)
    assert ckpt["device"].startswith("cuda") and "cuda_rng" in ckpt


def test_resume_on_cuda_continues_the_run_value_for_value(tmp_path, monkeypatch):
    """Killed right after the checkpoint of iteration 3, resumed: the metrics of the run never
    interrupted (on a deterministic device; CUDA's atomics could make this fail, and would show it)."""
    ref, run = tmp_path / "ref", tmp_path / "run"
    train(compose_cfg("method=proposed"), ref)
    real = loop.save_checkpoint

    def killed_after(state, path):
        real(state, path)
        if state["iteration"] == 3:
            raise KeyboardInterrupt("killed after the checkpoint of iteration 3")

    monkeypatch.setattr(loop, "save_checkpoint", killed_after)
    with pytest.raises(KeyboardInterrupt):
        train(compose_cfg("method=proposed"), run)
    monkeypatch.undo()
    train(compose_cfg(f"resume={run}"), tmp_path / "unused")
    rows = lambda r: [x for x in (r / "metrics.csv").read_text().splitlines() if ",time/" not in x]  # noqa: E731
    assert rows(run) == rows(ref)


def test_the_buffer_codec_packs_from_and_unpacks_onto_the_device():
    storage = TensorDict({"agents": TensorDict({"observation": torch.randn(6, 2, 3, device="cuda")}, [6, 2], device="cuda"),
                          "next": TensorDict({"agents": TensorDict({"observation": torch.randn(6, 2, 3, device="cuda")},
                                                                   [6, 2], device="cuda")}, [6], device="cuda")},
                         [6], device="cuda")
    back = unpack(pack(storage, 6), device="cuda")
    assert back.device.type == "cuda" and back["agents"].batch_size == torch.Size([6, 2])
    for key in storage.keys(True, True):
        assert torch.equal(back.get(key), storage.get(key)), key
