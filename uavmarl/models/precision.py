"""``trainer.precision``: the networks' forward passes in bfloat16 autocast (docs/model.md,
"Choices where the paper is silent or differs").

Under ``bf16`` every forward pass of a method's networks (collection, the loss, evaluation) runs
inside ``torch.autocast(dtype=torch.bfloat16)``: the matrix products compute in bfloat16, while the
weights, their gradients' accumulation and Adam's state stay float32. What a policy writes into
the rollout (logits, actions, values) is cast back to float32, so the replay buffer, the world and
everything downstream see float32 only; the world's physics never runs under autocast.
"""
from __future__ import annotations

import contextlib
import warnings

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

PRECISIONS = ("fp32", "bf16")


def fast_bf16(device: torch.device | str) -> bool:
    """Whether ``device`` computes bfloat16 matrix products natively: a CUDA GPU with bf16 units
    (Ampere and later), or a CPU with AVX512-BF16 or AMX."""
    device = torch.device(device)
    if device.type == "cuda":
        return torch.cuda.is_bf16_supported(including_emulation=False)
    return bool(torch.cpu._is_avx512_bf16_supported() or torch.cpu._is_amx_tile_supported())


def resolve_precision(precision: str, device: torch.device | str) -> str:
    """``precision``, or ``fp32`` with a notice where ``bf16`` is asked for and ``device`` has no
    fast bfloat16 (emulated bf16 would be slower than float32)."""
    if precision not in PRECISIONS:
        raise ValueError(f"trainer.precision: must be one of {list(PRECISIONS)}, got {precision!r}")
    if precision == "bf16" and not fast_bf16(device):
        warnings.warn(f"trainer.precision=bf16: {torch.device(device)} has no fast bfloat16 (no AVX512-BF16 or "
                      "AMX on a CPU, no bf16 units on a GPU); running in fp32", RuntimeWarning, stacklevel=2)
        return "fp32"
    return precision


def autocast(precision: str, device: torch.device | str):
    """The context of ``precision``'s forward passes on ``device``: bfloat16 autocast, or nothing."""
    if precision == "bf16":
        return torch.autocast(torch.device(device).type, dtype=torch.bfloat16)
    return contextlib.nullcontext()


class Autocast(TensorDictModuleBase):
    """``module`` (a policy) run under :func:`autocast`, each bfloat16 entry it writes back in float32."""

    def __init__(self, module: TensorDictModuleBase, precision: str, device: torch.device | str):
        super().__init__()
        self.module, self.precision, self.device = module, precision, torch.device(device)
        self.in_keys, self.out_keys = module.in_keys, module.out_keys

    def forward(self, td: TensorDictBase, **kwargs) -> TensorDictBase:
        with autocast(self.precision, self.device):
            td = self.module(td, **kwargs)
        for key in self.out_keys:
            value = td.get(key, None)
            if isinstance(value, torch.Tensor) and value.dtype == torch.bfloat16:
                td.set(key, value.float())
        return td
