# python scripts/meshes.py catalog.path=FILE [objects=[dawn,bennu]] [keypoints=false]
# What the package makes of each object of a catalog: what was read and repaired, its size, its Harris3D and graph
# keypoints at the object-relative defaults, and the nearest built-in object by shape (D2).
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: a user catalog YAML (prlearn.catalog.user_mesh)
  - _self_

objects: []            # empty: every object of the catalog
keypoints: true        # Harris3D and keypoint-graph counts (seconds per object)
task_name: meshes
progress: true
