# logger=tensorboard: the CSV log and a TensorBoard log (needs `pip install tensorboard`).
defaults:
  - csv
tensorboard:
  _target_: lightning.pytorch.loggers.TensorBoardLogger
  name: logs
  version: tensorboard
