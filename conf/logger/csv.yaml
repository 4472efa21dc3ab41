# Lightning loggers by name, each built with hydra.utils.instantiate and save_dir = the bin's folder.
csv:
  _target_: lightning.pytorch.loggers.CSVLogger
  name: logs
  version: ""
