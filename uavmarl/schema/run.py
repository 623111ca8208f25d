"""Schema of the ``trainer`` node (``configs/trainer/*.yaml``) and of the root config's own keys
(``seed``, ``device``, ``num_envs``)."""
from __future__ import annotations

import dataclasses
from typing import Any, Optional

import torch
from omegaconf import OmegaConf

from uavmarl.schema.base import Schema, choice, number

AUTO = "auto"


def untimed(max_minutes, episodes):
    """The trainer presets' ``episodes: ${untimed:${.max_minutes},N}``: ``N`` episodes, or no
    episode budget (None) when a time budget is given, so that ``trainer.max_minutes=10`` alone
    makes a 10-minute run; ``trainer.episodes=N`` given too ends the run at whichever comes first."""
    return episodes if max_minutes is None else None


OmegaConf.register_new_resolver("untimed", untimed, replace=True)


def check_num_threads(value) -> None:
    """``ValueError`` naming ``trainer.num_threads`` unless ``value`` is ``"auto"`` or an int >= 1."""
    if value == AUTO:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        TrainerConfig.fail("num_threads", f"must be '{AUTO}' or an integer >= 1, got {value!r}")


@dataclasses.dataclass(kw_only=True)
class TrainerConfig(Schema):
    """How long a run trains, how it evaluates and checkpoints (``configs/trainer/quick.yaml``)."""

    where = "trainer"

    name: str
    episodes: Optional[int] = number(ge=1)  # None: no episode budget (then max_minutes is the run's length)
    max_minutes: Optional[float] = number(gt=0, default=None)  # a wall-clock budget; None: none (docs/usage.md, "Time budgets")
    updates_per_batch: int = number(ge=0)
    batch_size: int = number(ge=1)
    buffer_size: int = number(ge=1)
    priority_alpha: float = number(ge=0, le=1)  # prioritized replay's exponent (0: uniform replay; docs/model.md)
    priority_beta: float = number(ge=0, le=1)  # how much of its bias the importance weights correct (1: all)
    warmup_episodes: int = number(ge=0)
    eval_every: int = number(ge=0)
    eval_envs: int = number(ge=1)
    final_eval_envs: int = number(ge=0)
    final_eval_seed: int = number(ge=0)
    checkpoint_every: int = number(ge=1)
    checkpoint_buffer: bool  # false: checkpoints without the replay buffer (a resume is then not exact)
    num_threads: Any  # "auto" or an int >= 1
    compile: bool
    precision: str = choice("fp32", "bf16", default="fp32")  # bf16: the networks' forward passes under bfloat16 autocast
    progress: bool

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.buffer_size < self.batch_size:
            self.fail("buffer_size", f"must be >= trainer.batch_size={self.batch_size}, got {self.buffer_size}")
        check_num_threads(self.num_threads)
        if self.episodes is None and self.max_minutes is None:
            self.fail("episodes", "must be given unless trainer.max_minutes is (a run needs a budget), got None")


@dataclasses.dataclass(kw_only=True)
class RunConfig(Schema):
    """The root config's own keys (``resume`` aside, which names a checkpoint)."""

    seed: int = number(ge=0)
    device: str  # cpu | cuda | cuda:N
    num_envs: int = number(ge=1)

    def __post_init__(self) -> None:
        super().__post_init__()
        try:
            dev = torch.device(self.device)
        except (RuntimeError, TypeError):
            self.fail("device", f"must be cpu, cuda or cuda:N, got {self.device!r} (not a torch device)")
        if dev.type not in ("cpu", "cuda"):
            self.fail("device", f"must be cpu, cuda or cuda:N, got {self.device!r}")
        if dev.type == "cuda" and not torch.cuda.is_available():
            self.fail("device", f"{self.device!r} requested but CUDA is not available")
