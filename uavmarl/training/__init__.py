"""Training: config checks, the loop, logging and checkpoints."""
from uavmarl.training.loop import evaluate, train

__all__ = ["evaluate", "train"]
