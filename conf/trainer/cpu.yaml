# lightning.Trainer, built with hydra.utils.instantiate (prlearn.learn.training.build_trainer adds the run
# folder, loggers, callbacks, progress bar and a warm-started bin's max_epochs).
_target_: lightning.Trainer
max_epochs: 20
accelerator: cpu
devices: 1
strategy: auto
precision: 32-true
deterministic: true
log_every_n_steps: 10
