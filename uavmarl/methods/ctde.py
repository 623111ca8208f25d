"""Proposed and Comp2: CTDE off-policy actor-critic (the paper's Algorithm 1) on TorchRL's
``DiscreteSACLoss`` (with a choice of actor objective and TD target, methods/losses.py):
per-agent actors (CommNet leader + DNN followers, or all CommNet), a centralised critic
``Q_m`` per agent (``method.critic``, uavmarl/models/critics.py; by default dueling,
``V_m(o_1..o_M) + A_m(x_m, .)`` with the advantage reading the own observation) with twin target
copies, replay and epsilon-greedy exploration on top of the sampled action."""
from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule
from torchrl.modules import ProbabilisticActor, ValueOperator

from uavmarl.methods.base import OffPolicyMethod
from uavmarl.methods.losses import DiscreteSACActorLoss
from uavmarl.models import build_actor_net, build_critic_net
from uavmarl.models.critics import message_widths
from uavmarl.models.precision import autocast

OBS, LOGITS, ACTION_VALUE = ("agents", "observation"), ("agents", "logits"), ("agents", "action_value")
MESSAGES = ("agents", "messages")  # what each actor heard [*B, M, W], for critic.advantage: heard


class CTDEActorCritic(OffPolicyMethod):
    def __init__(self, cfg, env, **kwargs):
        super().__init__(cfg, env, **kwargs)
        M, D, A, dev = self.n_agents, self.obs_dim, self.n_actions, env.device
        self.actor_net = actor_net = build_actor_net(cfg.actor, D, A, M, device=dev)
        self.actor = ProbabilisticActor(
            TensorDictModule(actor_net, in_keys=[OBS], out_keys=[LOGITS]),
            spec=env.full_action_spec_unbatched["agents", "action"], in_keys={"logits": LOGITS},
            out_keys=[env.action_key], distribution_class=torch.distributions.Categorical, return_log_prob=False,
        )
        # the joint-action critic reads a_{-m} too; the heard advantage the actors' messages, where any actor hears
        self.hears = cfg.critic.trunk == "dueling" and cfg.critic.advantage == "heard" and any(message_widths(cfg.actor, M))
        critic_in = [OBS, env.action_key] if cfg.critic.trunk == "joint_action" else [OBS, MESSAGES] if self.hears else [OBS]
        critic = ValueOperator(build_critic_net(cfg.critic, D, A, M, device=dev, actor=cfg.actor), in_keys=critic_in, out_keys=[ACTION_VALUE])
        self.loss = DiscreteSACActorLoss(
            self.actor, critic, num_actions=A, action_space="categorical", num_qvalue_nets=cfg.num_qvalue_nets,
            target_entropy_weight=cfg.target_entropy_weight, alpha_init=cfg.alpha_init, fixed_alpha=cfg.fixed_alpha,
            delay_qvalue=not cfg.crossq,  # CrossQ has no target critic
            loss_function=cfg.critic_loss, actor_loss=cfg.actor_loss,
            value_target=cfg.value_target, crossq=cfg.crossq,
        )
        self.loss.set_keys(
            action_value=ACTION_VALUE, action=env.action_key, reward=env.reward_key,
            done=("agents", "done"), terminated=("agents", "terminated"),
        )
        groups = [
            {"name": "actor", "params": list(self.loss.actor_network_params.values(True, True)), "lr": cfg.actor_lr},
            {"name": "critic", "params": list(self.loss.qvalue_network_params.values(True, True)), "lr": cfg.lr},
            {"name": "alpha", "params": [self.loss.log_alpha], "lr": cfg.alpha_lr},
        ]
        self._finish(self.actor, groups, targets=not cfg.crossq)

    def update(self, sample):
        """One gradient step; under ``critic.advantage: heard`` the sample first gets what each actor
        hears now, at ``s`` and ``s'`` (:meth:`LeaderFollowerNet.messages`), detached: the critic
        credits hearing through it and no critic gradient reaches the actor."""
        if self.hears:
            self.add_messages(sample)
        return super().update(sample)

    def add_messages(self, td):
        """``td`` with what each actor hears now (``MESSAGES [*B, M, W]``) beside its observations, and
        beside ``next``'s where ``td`` has them, detached: the input of the heard critic (in place), in float32."""
        with torch.no_grad(), autocast(self.precision, self.env.device):
            td.set(MESSAGES, self.actor_net.messages(td.get(OBS)).float())
            if ("next", *OBS) in td.keys(True):
                td.set(("next", *MESSAGES), self.actor_net.messages(td.get(("next", *OBS))).float())
        return td
