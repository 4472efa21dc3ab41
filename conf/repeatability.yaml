# python scripts/repeatability.py [study.trials=N] [study.meshes=[bunny,bennu]] [study.operators=[cotangent,mesh]]
# Keypoint repeatability under signal and vertex noise for every LBO (DoG) and Harris3D; the seed's Fig. 3.
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: a user catalog YAML (prlearn.catalog.user_mesh)
  - repeatability_defaults       # study, picture: the dataclass defaults (prlearn.tasks.repeatability)
  - _self_

task_name: repeatability
progress: true
