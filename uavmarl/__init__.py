"""uavmarl: cooperative multi-UAV mmWave mobile access with multi-agent deep RL on TorchRL."""
import uavmarl.schema  # noqa: F401  registers the config schema in Hydra's ConfigStore

__version__ = "0.1.0"
