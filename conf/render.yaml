# python scripts/render.py [dataset.name=NAME] [dataset.images_per_object_per_bin=N] [paths.renders=DIR]
defaults:
  - paths: default
  - hydra: default
  - camera: default
  - bins: seed
  - sensor: default
  - catalog: builtin
  - dataset: default
  - render: default
  - _self_

task_name: render
shard: 0
num_shards: 1
overwrite: false       # true: delete an existing dataset of this name first
progress: true
threads: null          # Dr.Jit threads (null: the cores this process may use); shards sharing a machine: cores / shards

hydra:
  sweep:
    subdir: shard${shard}

