# Lightning loggers by name, each built with hydra.utils.instantiate and save_dir = the bin's folder.
# MetricsCSVLogger is Lightning's CSV log that a resumed fit continues (prlearn.learn.logs).
csv:
  _target_: prlearn.learn.logs.MetricsCSVLogger
  name: logs
  version: ""
