# Lightning callbacks by name, each built with hydra.utils.instantiate. model_checkpoint is required: it writes
# the run's bin<k>/checkpoints/best.ckpt (best by monitor); its folder and file name are set by the run layout
# (prlearn.learn.run). The resume point, last.ckpt, is written after every epoch by a checkpoint of the run
# layout's own (prlearn.learn.training.resume_checkpoint), whatever this file says.
model_checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  monitor: val_acc
  mode: max
