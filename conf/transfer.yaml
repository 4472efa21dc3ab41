# python scripts/transfer.py run_dir=RUN catalog.path=FILE [objects=[bennu,dawn]] [images_per_object_per_bin=N]
# A trained run on renders of other meshes of its own objects: a user catalog whose entries replace built-ins by name
# (for example real shape models), rendered like the run's dataset; accuracy per object and bin, share flagged novel.
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: the other meshes (prlearn.catalog.user_mesh)
  - _self_

run_dir: ???
objects: []                      # empty: every object of the catalog file that the run knows
images_per_object_per_bin: 40    # test images per object and bin (each rendered with every sensor of the run)
seed: 4004                       # a seed the run's own datasets do not use
min_extent_px: 16.0
overwrite: false                 # true: render the other meshes again (after the catalog file was edited)
task_name: transfer
progress: true
