# python scripts/graph_recognition.py [graph_recognition.cnn_run=RUN or an evaluate.py out= folder] [graph_recognition.trials=N]
# Keypoint-graph recognition on rigid, noisy, re-meshed and silhouette-reconstructed catalog objects.
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: a user catalog YAML (prlearn.catalog.user_mesh)
  - graph_recognition_defaults       # recognition: the dataclass defaults (prlearn.tasks.graph_recognition)
  - _self_

task_name: graph_recognition
progress: true
