# python scripts/coi_bias.py [dataset.name=NAME dataset.images_per_object_per_bin=N] [study.sensors=[crisp]]
# Writes the sphere curves, the rendered check, the primitive tables and the catalog study into the run folder.
defaults:
  - paths: default
  - hydra: default
  - coi_bias_defaults       # study, analytic: the dataclass defaults (prlearn.tasks.coi_bias)
  - camera: default
  - bins: seed
  - sensor: default
  - catalog: builtin
  - dataset: default
  - render: default
  - _self_

dataset:                       # experiment=quick_stored's dataset (renders/quick): one rendering serves both
  name: quick
  images_per_object_per_bin: 1200
  splits: {train: 0.8, val: 0.1, test: 0.1}

task_name: coi_bias
catalog_study: true            # false: only the analytic part (no dataset needed)
progress: true
