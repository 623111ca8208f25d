"""Train a method on the UAV-BS world. Every experiment is a set of Hydra overrides:

    python scripts/train.py method=proposed env=pomdp seed=0
    python scripts/train.py -m method=proposed,comp1,comp2,random seed=0,1,2
    python scripts/train.py resume=outputs/2026-12-14/10-00-00

A bad value, path or resume is refused in one line before any work, leaving no run folder
(``HYDRA_FULL_ERROR=1`` shows the traceback); a resume continues in the run it resumes.
"""
from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from uavmarl.notices import one_line_errors, one_line_warnings
from uavmarl.run_dir import RunDir, remove_if_bare
from uavmarl.training import train
from uavmarl.training.checkpoint import resolve_checkpoint

one_line_warnings()


@hydra.main(config_path="../configs", config_name="config", version_base=None)
def main(cfg: DictConfig) -> float | None:
    """One training run; returns the greedy return on the held-out worlds (``final/return``,
    the objective a sweeper such as Optuna maximises), or None when ``trainer.final_eval_envs=0``.
    Ends by printing where the run was written, its headline figures and how to look at them."""
    job_dir = Path(HydraConfig.get().runtime.output_dir)
    if cfg.get("resume"):  # the run continues in its own folder: the one Hydra made for the job goes
        remove_if_bare(job_dir)
    with one_line_errors("train", on_error=lambda: remove_if_bare(job_dir)):
        metrics = train(cfg, job_dir)
    run_dir = RunDir.of(resolve_checkpoint(str(cfg.resume))).path if cfg.get("resume") else job_dir
    print(f"\nrun written to {run_dir}")
    names = [n for n in ("return", "support_rate", "overlap", "energy_final") if f"final/{n}" in metrics]
    if names:
        print(f"  {'':14s} {'last eval':>10s} {'held-out':>10s}")
        for n in names:
            print(f"  {n:14s} {metrics.get(f'eval/{n}', float('nan')):10.3g} {metrics[f'final/{n}']:10.3g}")
    dest = Path("outputs") / "results" / run_dir.name
    print(f"look at it:  tensorboard --logdir {run_dir}   |   python scripts/results.py collect {run_dir} {dest}"
          f" && python scripts/results.py report {dest}")
    return metrics.get("final/return")


if __name__ == "__main__":
    main()
