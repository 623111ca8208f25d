"""Proportional prioritized replay (Schaul et al., 2016, "Prioritized experience replay") as a
TorchRL :class:`~torchrl.data.replay_buffers.Sampler` in plain torch.

TorchRL's own ``PrioritizedSampler`` stands on a C++ sum tree that does not load with this
torch (docs/model.md, "Choices where the paper is silent or differs"); over a buffer of
``10^5`` slots a ``torch.multinomial`` draw is as cheap as the rest of an update.

Slot ``i`` holds ``p_i = (|δ_i| + eps)^α``; a new transition gets the largest ``p`` seen so far,
so it is sampled at least once soon. A sample draws ``B`` slots with replacement with
probability ``P(i) = p_i / Σ_j p_j`` and returns the importance weights
``w_i = (N P(i))^{-β} / max_j (N P(j))^{-β} = (p_i / min_j p_j)^{-β}`` in ``(0, 1]``
(``priority_weight``, ``[B]``), which the losses apply to their TD terms. The priorities are
part of the buffer's ``state_dict``, so a resumed run samples as the uninterrupted one.
"""
from __future__ import annotations

import torch
from torchrl.data.replay_buffers import Sampler


class PrioritizedSampler(Sampler):
    """Proportional PER over ``capacity`` slots with exponents ``alpha`` (how much the TD error
    shapes sampling; 0 is uniform) and ``beta`` (how much of the bias the weights correct; 1 all)."""

    def __init__(self, capacity: int, alpha: float, beta: float, eps: float = 1e-6, device="cpu"):
        if capacity < 1:
            raise ValueError(f"capacity: must be >= 1, got {capacity}")
        self.alpha, self.beta, self.eps = float(alpha), float(beta), float(eps)
        self.priority = torch.zeros(capacity, device=device)  # p_i of each slot (the storage's device); 0: never written
        self.max_priority = torch.ones((), device=device)  # the largest p given so far: a new slot's (kept on the device: no sync per update)

    def extend(self, index: torch.Tensor) -> None:
        self.priority[torch.as_tensor(index, dtype=torch.long, device=self.priority.device)] = self.max_priority

    def add(self, index: int) -> None:
        self.extend(torch.tensor([index]))

    def sample(self, storage, batch_size: int) -> tuple[torch.Tensor, dict]:
        p = self.priority[: len(storage)]
        if not len(p):
            raise RuntimeError("cannot sample from an empty replay buffer")
        index = torch.multinomial(p, batch_size, replacement=True, generator=self._rng)
        weight = (p[index] / p.min()).pow(-self.beta)
        return index, {"priority_weight": weight}

    def update_priority(self, index, priority, *, storage=None) -> None:
        """Slots ``index [B]`` get ``(|priority| + eps)^alpha`` (``priority [B]``, a TD error);
        a slot drawn twice keeps the last."""
        device = self.priority.device
        p = (torch.as_tensor(priority, dtype=torch.float32, device=device).detach().abs() + self.eps).pow(self.alpha)
        self.priority[torch.as_tensor(index, dtype=torch.long, device=device)] = p
        self.max_priority = torch.maximum(self.max_priority, p.max())

    def state_dict(self) -> dict:
        return {"priority": self.priority.clone(), "max_priority": self.max_priority.clone()}

    def load_state_dict(self, state_dict: dict) -> None:
        if state_dict["priority"].shape != self.priority.shape:
            raise ValueError(f"prioritized replay: the saved priorities have {state_dict['priority'].shape[0]} slots, "
                             f"the buffer {self.priority.shape[0]} (trainer.buffer_size changed)")
        self.priority.copy_(state_dict["priority"].to(self.priority.device))
        self.max_priority = torch.as_tensor(state_dict["max_priority"], dtype=torch.float32, device=self.priority.device)

    def _empty(self) -> None:
        self.priority.zero_()
        self.max_priority = torch.ones((), device=self.priority.device)

    def dumps(self, path) -> None:
        torch.save(self.state_dict(), f"{path}/sampler.pt")

    def loads(self, path) -> None:
        self.load_state_dict(torch.load(f"{path}/sampler.pt", weights_only=True))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(capacity={self.priority.shape[0]}, alpha={self.alpha}, beta={self.beta})"
