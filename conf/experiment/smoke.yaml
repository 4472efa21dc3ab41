# @package _global_
# About 35 s end to end (measured, 2 cores) on a tiny dataset (6 objects, 32 x 32 px): for tests and for trying the package out.
experiment_name: smoke
camera:
  width: 32
  height: 32
dataset:
  name: smoke
  objects: [cassini, hubble, dawn, bennu, eros, itokawa]
  images_per_object_per_bin: 40
  extent_px: [8, 24]
  max_offset_px: 2.0
render:
  spp: 4
model:
  channels: [8, 8, 16, 16, 16]
  fc: [32, 32, 32]
  num_classes: 6
  head_pool: 2
data:
  batch_size: 32
  outliers: {images_per_object_per_bin: 2}
trainer:
  max_epochs: 8
  log_every_n_steps: 1
eval:
  extent_sweep: {extent_px: [2, 24], images_per_object_per_bin: 4, seed: 1001}
  novelty: {images_per_object_per_bin: 2, seed: 2002}
  sensor_sweep: {images_per_object_per_bin: 2}
stream:                            # with data.source=stream: 12 batches of 6 objects x 2 views x 2 sensor draws
  batches_per_epoch: 12
  batches_per_block: 12
tracks:                            # 1 validation + 1 test track of 4 frames per object and bin; 1 novel track
  tracks_per_object_per_bin: 2
  novel_tracks_per_object_per_bin: 1
  frames: 4
  frames_reported: 4
