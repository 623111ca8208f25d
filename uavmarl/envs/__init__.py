"""The multi-UAV access world: config, world dynamics, observations and the TorchRL env."""
from uavmarl.envs.config import load_env_config
from uavmarl.envs.uavbs_env import UAVBSEnv

__all__ = ["UAVBSEnv", "load_env_config"]
