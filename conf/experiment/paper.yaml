# @package _global_
# The full-size study (a GPU, or a long CPU run): 2,000 images per object and bin, 40 epochs.
experiment_name: paper
dataset:
  name: paper
  images_per_object_per_bin: 2000
render:
  batch_size: 256
data:
  batch_size: 256
  outliers: {images_per_object_per_bin: 100}
trainer:
  max_epochs: 40
  accelerator: auto
eval:
  extent_sweep: {extent_px: [2, 48], images_per_object_per_bin: 200, seed: 1001}
  novelty: {images_per_object_per_bin: 200, seed: 2002}
