"""Roll out uniform random actions in the default world and print its metrics:

    python scripts/rollout.py num_envs=256 env=fomdp
"""
from __future__ import annotations

import hydra
import torch
from omegaconf import DictConfig

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.metrics import episode_metrics


@hydra.main(config_path="../configs", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    torch.manual_seed(cfg.seed)
    env = UAVBSEnv(cfg.env, num_envs=cfg.num_envs, device=cfg.device, seed=cfg.seed)
    rollout = env.rollout(env.cfg.episode_steps, break_when_any_done=False)
    print(f"random policy, {cfg.num_envs} episodes of {env.cfg.episode_steps} steps ({cfg.env.name}):")
    for name, value in episode_metrics(rollout, env.n_agents).items():
        print(f"  {name:22s} {value:10.3f}")


if __name__ == "__main__":
    main()
