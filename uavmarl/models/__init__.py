"""Networks: CommNet, the leader/follower policy, per-agent MLPs (nets) and the centralised critics (critics)."""
from uavmarl.models.commnet import CommNet, MultiAgentCommNet
from uavmarl.models.critics import build_critic_net
from uavmarl.models.nets import build_actor_net, build_mlp, xavier_init_
from uavmarl.models.policies import LeaderFollowerNet

__all__ = [
    "CommNet",
    "MultiAgentCommNet",
    "LeaderFollowerNet",
    "build_actor_net",
    "build_critic_net",
    "build_mlp",
    "xavier_init_",
]
