# python scripts/render.py [dataset.name=NAME] [dataset.images_per_object_per_bin=N] [paths.renders=DIR]
defaults:
  - paths: default
  - camera: default
  - bins: seed
  - sensor: default
  - catalog: builtin
  - dataset: default
  - _self_

render:
  variant: auto        # auto | cuda_ad_rgb | llvm_ad_rgb | scalar_rgb
  spp: 16
  batch_size: 128      # images per vectorised pass (and per resumable chunk)

shard: 0
num_shards: 1
overwrite: false       # true: delete an existing dataset of this name first
progress: true

hydra:
  run:
    dir: ${paths.outputs}/render/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: ${paths.outputs}/render-multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: shard${shard}
  job:
    chdir: false
