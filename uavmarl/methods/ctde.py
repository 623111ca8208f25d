"""Proposed and Comp2: CTDE off-policy actor-critic (the paper's Algorithm 1) on TorchRL's
``DiscreteSACLoss`` (with a choice of actor objective and TD target, methods/losses.py):
per-agent actors (CommNet leader + DNN followers, or all CommNet), a centralised critic
``Q_m`` per agent (``critic.trunk``; by default dueling, ``V_m(o_1..o_M) + A_m(x_m, .)`` with the advantage
reading the own observation, ``critic.advantage: own``, or what agent ``m``'s actor reads, ``actor``) with
twin target copies, replay and epsilon-greedy exploration on top of the sampled action."""
from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule
from torchrl.modules import ProbabilisticActor, ValueOperator

from uavmarl.methods.base import OffPolicyMethod
from uavmarl.methods.losses import DiscreteSACActorLoss
from uavmarl.models import build_actor_net, build_critic_net

OBS, LOGITS, ACTION_VALUE = ("agents", "observation"), ("agents", "logits"), ("agents", "action_value")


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
        critic_in = [OBS, env.action_key] if cfg.critic.trunk == "joint_action" else [OBS]  # joint: reads a_{-m} too
        critic = ValueOperator(build_critic_net(cfg.critic, D, A, M, device=dev, actor=cfg.actor.actor), in_keys=critic_in, out_keys=[ACTION_VALUE])
        self.loss = DiscreteSACActorLoss(
            self.actor, critic, num_actions=A, action_space="categorical", num_qvalue_nets=cfg.num_qvalue_nets,
            target_entropy_weight=cfg.target_entropy_weight, alpha_init=cfg.alpha_init, fixed_alpha=cfg.fixed_alpha,
            delay_qvalue=True,
            loss_function=cfg.critic_loss, actor_loss=cfg.actor_loss,
            value_target=cfg.value_target,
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
        self._finish(self.actor, groups)
