# python scripts/sfs.py [sfs.objects=[bennu,hubble]] [sfs.views=[1,3,14,50]] [sfs.extent_px=[16,48]]
# Shape from silhouette on rendered catalog objects: IoU and Chamfer versus views and extent (results.csv, PNG).
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: a user catalog YAML (prlearn.catalog.user_mesh)
  - sfs_defaults       # sfs: the dataclass defaults (prlearn.tasks.sfs)
  - _self_

task_name: sfs
progress: true
