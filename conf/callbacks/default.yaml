# Lightning callbacks by name, each built with hydra.utils.instantiate. model_checkpoint is required: it writes
# the run's bin<k>/checkpoints/best.ckpt (best by monitor) and last.ckpt (for resuming); its folder and file
# name are set by the run layout (prlearn.learn.run).
model_checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  monitor: val_acc
  mode: max
  save_last: true
