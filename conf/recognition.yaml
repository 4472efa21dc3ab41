# python scripts/recognition.py [recognition.cnn_run=RUN or an evaluate.py out= folder] [recognition.trials=N]
# Keypoint-graph recognition on rigid, noisy, re-meshed and silhouette-reconstructed catalog objects.
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: a user catalog YAML (prlearn.catalog.user_mesh)
  - recognition_defaults       # recognition: the dataclass defaults (prlearn.tasks.recognition)
  - _self_

task_name: recognition
progress: true
