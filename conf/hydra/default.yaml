# Shared by every script: each run writes into ${paths.outputs}/<task_name>/<date_time>, and the working
# directory stays where the script was started.
run:
  dir: ${paths.outputs}/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:                         # relative to the working directory: a launcher resolves it before ${hydra:...} exists
  dir: outputs/${task_name}-multirun/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
