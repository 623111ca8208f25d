"""Train a method on the UAV-BS world. Every experiment is a set of Hydra overrides:

    python scripts/train.py method=proposed env=pomdp seed=0
    python scripts/train.py -m method=proposed,comp1,comp2,random seed=0,1,2
    python scripts/train.py resume=outputs/2026-12-14/10-00-00
"""
from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from uavmarl.training import train


@hydra.main(config_path="../configs", config_name="config", version_base=None)
def main(cfg: DictConfig) -> float | None:
    """One training run; returns the greedy return on the held-out worlds (``final/return``,
    the objective a sweeper such as Optuna maximises), or None when ``trainer.final_eval_envs=0``."""
    metrics = train(cfg, Path(HydraConfig.get().runtime.output_dir))
    shown = {k: v for k, v in metrics.items() if k.startswith(("eval/", "final/")) and "agent" not in k}
    print("final:", ", ".join(f"{k}={v:.3g}" for k, v in sorted(shown.items())))
    return metrics.get("final/return")


if __name__ == "__main__":
    main()
