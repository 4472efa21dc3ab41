# @package _global_
# experiment=quick_shapes with varied appendages: each shape variant also widens the object's booms, antennas
# and struts by up to 4 x and leaves out each long one with probability 0.3 (prlearn.catalog.variants), as
# models of one spacecraft differ (a printable model thickens or drops its booms). Measured against quick_shapes
# on the run's own test set and on renders of real shape models (scripts/transfer.py): docs/meshes.md.
defaults:
  - quick_shapes
experiment_name: quick_appendages
stream:
  shape_appendage_width: 4.0
  shape_appendage_stowed: 0.3
