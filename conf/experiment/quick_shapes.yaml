# @package _global_
# experiment=quick_pool with a family of shapes per object: each streamed view shows one of four shape
# variants of its object (prlearn.catalog.variants: the catalog's mesh and three stretched, smoothly warped
# draws), so the networks learn a class rather than one mesh. Measured against quick_pool on the run's own
# test set and on renders of real shape models (scripts/transfer.py): docs/meshes.md.
defaults:
  - quick_pool
experiment_name: quick_shapes
stream:
  shape_variants: 4
