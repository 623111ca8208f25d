"""Bridges to other frameworks. Each submodule needs its framework installed and is imported
on its own: ``uavmarl.integrations.benchmarl`` (BenchMARL 1.5.2 with torchrl 0.11; see
README, "BenchMARL and PettingZoo"). The PettingZoo env is ``uavmarl.envs.pettingzoo``."""
