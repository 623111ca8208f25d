"""TorchRL's discrete SAC with a choice of actor objective.

``sac`` is TorchRL's own: ``E_{a~pi}[alpha log pi(a|o) - min_k Q_k(s, a)]``, the reverse KL from
``pi`` to the Boltzmann policy ``softmax(Q / alpha)``. Its gradient in the logits,
``pi(a) (Q(a) - E_pi Q - alpha (log pi(a) + H))``, vanishes once ``pi`` is nearly one-hot, so an
actor that saturates early on a poor action stays there (docs/decisions.md).

``kl`` is the forward KL ``KL(softmax(min_k Q_k / alpha) || pi)``, a cross-entropy to the same
Boltzmann target: its gradient in the logits is ``pi - softmax(Q / alpha)``, which never
vanishes while the actor disagrees with its critic. Both have the same fixed point.

The TD target's next-state value is ``value_target``: ``actor`` is TorchRL's,
``V(s') = E_{a'~pi}[min_k Qt_k(s', a') - alpha log pi(a'|o')]``, the value of the current actor;
``boltzmann`` is soft Q-learning's (Haarnoja et al., 2017),
``V(s') = alpha logsumexp_a' (min_k Qt_k(s', a') / alpha)``, the value of the critic's own
Boltzmann policy ``softmax(Q / alpha)`` (the target of the ``kl`` actor), which tends to
``max_a' Q`` as ``alpha -> 0``: the critic no longer waits for the actor to improve.

With ``crossq`` (CrossQ, Bhatt et al., ICLR 2024) there is no target critic: ``s`` and ``s'`` go
through the (batch-renormalised) critic in one forward, so its normalisation sees both, and the
TD target is that forward's ``s'`` half, detached, with the same next-state value.

A critic that reads the joint action (``critic.trunk: joint_action``) scores agent ``m``'s own
actions given the others' actions: in the critic and actor terms those are the replay batch's;
in the TD target, where the replay holds no next action, they are drawn from the current actors
at the next state.
"""
from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torch import Tensor
from torchrl.objectives import DiscreteSACLoss
from torchrl.objectives.utils import distance_loss

ACTOR_LOSSES = ("sac", "kl")
VALUE_TARGETS = ("actor", "boltzmann")


class DiscreteSACActorLoss(DiscreteSACLoss):
    """``DiscreteSACLoss`` whose actor term is ``actor_loss`` (``sac`` | ``kl``), whose TD target's
    next-state value is ``value_target`` (``actor`` | ``boltzmann``) and whose critic runs once per
    update on ``s`` (:meth:`forward`); the rest is TorchRL's."""

    def __init__(self, *args, actor_loss: str, value_target: str, crossq: bool = False, **kwargs):
        if actor_loss not in ACTOR_LOSSES:
            raise ValueError(f"method.actor_loss: must be one of {list(ACTOR_LOSSES)}, got {actor_loss!r}")
        if value_target not in VALUE_TARGETS:
            raise ValueError(f"method.value_target: must be one of {list(VALUE_TARGETS)}, got {value_target!r}")
        super().__init__(*args, **kwargs)
        self.actor_objective, self.value_target, self.crossq = actor_loss, value_target, crossq

    def _compute_target(self, tensordict: TensorDictBase) -> Tensor:
        action_key = self.tensor_keys.action
        tensordict = tensordict.clone(False)
        if action_key in self.qvalue_network.in_keys:  # the joint-action critic: a'_{-m} from the actors
            with torch.no_grad(), self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
                next_action = self.actor_network.get_dist(tensordict.get("next").clone(False)).sample()
            tensordict.set(("next", action_key), next_action)  # a nested key: ("next", "agents", "action")
        if self.value_target == "actor":
            return super()._compute_target(tensordict)
        with torch.no_grad():
            next_q = self._vmap_qnetworkN0(tensordict.get("next").clone(False), self.target_qvalue_network_params)
            return self._bootstrap(tensordict, next_q.get(self.tensor_keys.action_value))

    def _bootstrap(self, tensordict: TensorDictBase, next_q: Tensor) -> Tensor:
        """The TD target ``[*B, M]`` from the critics' values at ``s'`` (``next_q [K, *B, M, A]``, no
        gradient): the next-state value of :attr:`value_target` (the actor's ``E_pi'[min Q - alpha
        log pi']``, as TorchRL's, or ``alpha logsumexp(min Q / alpha)``) through the value estimator."""
        min_q, alpha = next_q.min(0)[0], self._alpha.detach()  # [*B, M, A]
        if self.value_target == "actor":
            with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
                dist = self.actor_network.get_dist(tensordict.get("next").clone(False))
            value = (dist.probs * (min_q - alpha * dist.logits)).sum(-1, keepdim=True)
        else:
            value = alpha * torch.logsumexp(min_q / alpha, dim=-1, keepdim=True)
        tensordict.set(("next", self.value_estimator.tensor_keys.value), value)
        return self.value_estimator.value_estimate(tensordict).squeeze(-1)

    def _q_and_target(self, tensordict: TensorDictBase) -> tuple[Tensor, Tensor]:
        """The critics' values at ``s`` ``[K, *B, M, A]`` (with gradient) and the TD target ``[*B, M]``:
        with :attr:`crossq` both from one forward over ``s`` and ``s'`` stacked on the batch, else the
        target from the target critics (:meth:`_compute_target`) and the values from a forward on ``s``."""
        keys = self.qvalue_network.in_keys
        if not self.crossq:
            target = self._compute_target(tensordict)
            return self._vmap_qnetworkN0(tensordict.select(*keys), self.qvalue_network_params).get(self.tensor_keys.action_value), target
        n = tensordict.shape[0]
        both = torch.cat([tensordict.select(*keys), tensordict.get("next").select(*keys)], 0)
        q = self._vmap_qnetworkN0(both, self.qvalue_network_params).get(self.tensor_keys.action_value)  # [K, 2B, M, A]
        with torch.no_grad():
            target = self._bootstrap(tensordict.clone(False), q[:, n:].detach())
        return q[:, :n], target

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        """TorchRL's three terms with the critic run once on ``s``: its output, detached, is the
        actor term's ``min_k Q_k(s, .)`` (TorchRL's ``actor_loss`` runs the critic again, with
        detached parameters, for the same values). The TD target and the temperature term are
        TorchRL's; each term is the mean over the batch (TorchRL's default ``reduction``), the TD
        term weighted by ``priority_weight`` where a prioritized buffer gave it; ``td_error``
        ``[*B, M]`` is written into ``tensordict``."""
        q, target = self._q_and_target(tensordict)  # [K, *B, M, A], [*B, M]
        action = tensordict.get(self.tensor_keys.action)
        chosen = q.gather(-1, action.expand(q.shape[0], *action.shape).unsqueeze(-1)).squeeze(-1)  # [K, *B, M]
        # prioritized replay: the batch's importance weights [*B, M] on the TD term (TorchRL's weighted mean),
        # and each agent's |TD error| (the larger over the critics) as its priority
        weights = self._maybe_get_priority_weight(tensordict)
        loss_qvalue = self._reduce_loss(distance_loss(chosen, target.expand_as(chosen), loss_function=self.loss_function).sum(0),
                                        weights=weights)
        tensordict.set(self.tensor_keys.priority, (chosen.detach() - target).abs().amax(0))

        with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            dist = self.actor_network.get_dist(tensordict.clone(False))
        log_pi, pi = dist.logits, dist.probs  # normalised log pi, [*B, M, A]
        min_q = q.detach().min(0)[0]
        if self.actor_objective == "sac":  # E_pi[alpha log pi - min Q]
            loss_actor = (pi * (self._alpha * log_pi - min_q)).sum(-1)
        else:  # cross-entropy H(softmax(min Q / alpha), pi) = KL + const
            loss_actor = -(torch.softmax(min_q / self._alpha.detach(), dim=-1) * log_pi).sum(-1)
        neg_entropy = (pi * log_pi).sum(-1).detach()
        out = TensorDict({"loss_actor": loss_actor.mean(), "loss_qvalue": loss_qvalue,
                          "loss_alpha": self._alpha_loss(neg_entropy).mean(), "alpha": self._alpha,
                          "entropy": -neg_entropy.mean()})
        # TorchRL's release of the weak references its functional parameters leave behind: memory, not values
        self._clear_weakrefs(tensordict, out, "actor_network_params", "qvalue_network_params",  # pragma: no mutate
                             "target_actor_network_params", "target_qvalue_network_params",  # pragma: no mutate
                             "target_value_network_params", "value_network_params")  # pragma: no mutate
        return out
