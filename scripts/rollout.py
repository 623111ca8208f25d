"""Roll out uniform random actions in the default world and print its metrics:

    python scripts/rollout.py num_envs=256 env=fomdp

It writes nothing: the folder Hydra makes for the job is removed again.
"""
from __future__ import annotations

from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.metrics import episode_metrics
from uavmarl.notices import one_line_errors, one_line_warnings
from uavmarl.run_dir import remove_if_bare

one_line_warnings()


@hydra.main(config_path="../configs", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    remove_if_bare(Path(HydraConfig.get().runtime.output_dir))
    torch.manual_seed(cfg.seed)
    with one_line_errors("rollout"):
        env = UAVBSEnv(cfg.env, num_envs=cfg.num_envs, device=cfg.device, seed=cfg.seed)
    rollout = env.rollout(env.cfg.episode_steps, break_when_any_done=False)
    print(f"random policy, {cfg.num_envs} episodes of {env.cfg.episode_steps} steps ({cfg.env.name}):")
    for name, value in episode_metrics(rollout, env.n_agents).items():
        print(f"  {name:22s} {value:10.3f}")


if __name__ == "__main__":
    main()
