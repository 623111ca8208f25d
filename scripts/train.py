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
def main(cfg: DictConfig) -> None:
    metrics = train(cfg, Path(HydraConfig.get().runtime.output_dir))
    shown = {k: v for k, v in metrics.items() if k.startswith("eval/") and "agent" not in k}
    print("final:", ", ".join(f"{k}={v:.3g}" for k, v in sorted(shown.items())))


if __name__ == "__main__":
    main()
