"""TorchRL's discrete SAC with a choice of actor objective.

``sac`` is TorchRL's own: ``E_{a~pi}[alpha log pi(a|o) - min_k Q_k(s, a)]``, the reverse KL from
``pi`` to the Boltzmann policy ``softmax(Q / alpha)``. Its gradient in the logits,
``pi(a) (Q(a) - E_pi Q - alpha (log pi(a) + H))``, vanishes once ``pi`` is nearly one-hot, so an
actor that saturates early on a poor action stays there (docs/learning.md).

``kl`` is the forward KL ``KL(softmax(min_k Q_k / alpha) || pi)``, a cross-entropy to the same
Boltzmann target: its gradient in the logits is ``pi - softmax(Q / alpha)``, which never
vanishes while the actor disagrees with its critic. Both have the same fixed point.

A critic that reads the joint action (``critic.trunk: joint_action``) scores agent ``m``'s own
actions given the others' actions: in the critic and actor terms those are the replay batch's;
in the TD target, where the replay holds no next action, they are drawn from the current actors
at the next state.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torch import Tensor
from torchrl.objectives import DiscreteSACLoss

ACTOR_LOSSES = ("sac", "kl")


class DiscreteSACActorLoss(DiscreteSACLoss):
    """``DiscreteSACLoss`` whose actor term is ``actor_loss`` (``sac`` | ``kl``); critic, temperature
    and targets are TorchRL's unchanged."""

    def __init__(self, *args, actor_loss: str = "sac", **kwargs):
        if actor_loss not in ACTOR_LOSSES:
            raise ValueError(f"method.actor_loss: must be one of {list(ACTOR_LOSSES)}, got {actor_loss!r}")
        super().__init__(*args, **kwargs)
        self.actor_objective = actor_loss

    def _compute_target(self, tensordict: TensorDictBase) -> Tensor:
        action_key = self.tensor_keys.action
        if action_key not in self.qvalue_network.in_keys:
            return super()._compute_target(tensordict)
        with torch.no_grad(), self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            next_action = self.actor_network.get_dist(tensordict.get("next").clone(False)).sample()
        tensordict = tensordict.clone(False)
        tensordict.set(("next", *action_key) if isinstance(action_key, tuple) else ("next", action_key), next_action)
        return super()._compute_target(tensordict)

    def actor_loss(self, tensordict: TensorDictBase) -> tuple[Tensor, dict[str, Tensor]]:
        if self.actor_objective == "sac":
            return super().actor_loss(tensordict)
        with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            dist = self.actor_network.get_dist(tensordict.clone(False))
        log_prob = dist.logits  # normalised log pi, [*B, M, A]
        td_q = self._vmap_qnetworkN0(tensordict.select(*self.qvalue_network.in_keys, strict=False),
                                     self._cached_detached_qvalue_params)
        min_q = td_q.get(self.tensor_keys.action_value).min(0)[0]  # [*B, M, A], no gradient
        target = torch.softmax(min_q / self._alpha.detach(), dim=-1)
        loss = -(target * log_prob).sum(-1)  # cross-entropy H(target, pi) = KL + const
        loss = self._reduce_loss(loss, tensordict=tensordict, weights=self._maybe_get_priority_weight(tensordict))
        return loss, {"log_prob": (log_prob.exp() * log_prob).sum(-1).detach()}
