"""Comp1: independent Q-learning with TorchRL's ``DQNLoss``: one DNN per agent on its own
observation, a target network and epsilon-greedy exploration; with ``method.double_dqn`` the TD
target's next action is the online network's argmax, valued by the target network (van Hasselt
et al., 2016), instead of the target network's max; with ``method.dueling`` each agent's network
gives a state value and the advantages, ``Q = V + A - mean A`` (Wang et al., 2016)."""
from __future__ import annotations

from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule
from torchrl.modules import QValueModule, SafeSequential
from torchrl.objectives import DQNLoss

from uavmarl.methods.base import OffPolicyMethod
from uavmarl.models.nets import build_q_net

OBS, ACTION_VALUE, CHOSEN = ("agents", "observation"), ("agents", "action_value"), ("agents", "chosen_action_value")


class IndependentQLearning(OffPolicyMethod):
    def __init__(self, cfg, env, **kwargs):
        super().__init__(cfg, env, **kwargs)
        net = build_q_net(cfg.actor, self.obs_dim, self.n_actions, self.n_agents, dueling=cfg.dueling, device=env.device)
        qnet = SafeSequential(
            TensorDictModule(net, in_keys=[OBS], out_keys=[ACTION_VALUE]),
            QValueModule(action_value_key=ACTION_VALUE, spec=env.full_action_spec_unbatched,
                         out_keys=[env.action_key, ACTION_VALUE, CHOSEN]),
        )
        self.loss = DQNLoss(qnet, delay_value=True, double_dqn=cfg.double_dqn, action_space=env.full_action_spec_unbatched["agents", "action"])
        self.loss.set_keys(
            action_value=ACTION_VALUE, action=env.action_key, value=CHOSEN, reward=env.reward_key,
            done=("agents", "done"), terminated=("agents", "terminated"),
        )
        groups = [{"name": "qvalue", "params": list(self.loss.value_network_params.values(True, True)), "lr": cfg.lr}]
        self._finish(qnet, groups)

    def priority(self, sample: TensorDictBase):
        """``DQNLoss`` writes the squared TD error as ``td_error``: its root is the ``|TD error|``."""
        return super().priority(sample).sqrt()
