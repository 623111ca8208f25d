# Weights & Biases through torchrl.record.loggers.WandbLogger (pip install -e ".[wandb]"). Offline by
# default: the run is written to <run dir>/wandb/offline-run-*; upload it later with `wandb sync DIR`.
backend: wandb
project: uavmarl
offline: true
