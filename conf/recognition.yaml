# python scripts/recognition.py [recognition.cnn_run=outputs/train/quick/RUN] [recognition.trials=N]
# Keypoint-graph recognition on rigid, noisy, re-meshed and silhouette-reconstructed catalog objects.
defaults:
  - paths: default
  - hydra: default
  - _self_

recognition:
  objects: []                    # empty: the 14 built-in objects (the catalog of graphs)
  edge_fraction: 0.06            # catalog meshes subdivided to edges <= 6 % of their radius
  remesh_edge_fraction: 0.045    # the re-meshed case: 4.5 % instead
  trials: 3
  vertex_levels: [0.01, 0.02, 0.05, 0.1]   # x mean edge (the repeatability study's vertex levels)
  sfs_extents_px: [16, 32, 48]
  sfs_views: 30
  sfs_methods: [sphere, voxel]
  seed: 0
  variant: auto
  cnn_run: null                  # a trained run folder, for the CNN column (its eval/accuracy_vs_extent.csv)

task_name: recognition
progress: true
