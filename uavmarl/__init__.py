"""uavmarl: cooperative multi-UAV mmWave mobile access with multi-agent deep RL on TorchRL."""
__version__ = "0.1.0"
