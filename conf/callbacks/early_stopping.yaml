# callbacks=early_stopping: the default checkpointing, and stop a bin when val_acc has not improved for
# `patience` epochs.
defaults:
  - default
early_stopping:
  _target_: lightning.pytorch.callbacks.EarlyStopping
  monitor: val_acc
  mode: max
  patience: 3
