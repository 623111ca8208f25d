# TensorBoard events in <run dir>/tb (torchrl.record.loggers.TensorboardLogger), the default:
#   tensorboard --logdir outputs
backend: tensorboard
