# @package _global_
# The full-size study: every bin trains 48 epochs of 480 batches (1.29 M training images per bin) with randomised
# sensors, on a pool of streamed views (stream.pool_batches): the stream's first 10,080 batches (282,240 views,
# 20,160 per object and bin, 21 x the quick set's training views), rendered once into RAM as crops, so an epoch
# costs the training step alone and each image is seen 2.3 times; the networks subtract the sky's noise floor, as
# the main job's do. Only the validation and test views are stored (quick's, by seed). Measured time and figures:
# docs/recognition.md. A GPU: trainer=gpu render.variant=cuda_ad_rgb.
defaults:
  - quick_stream
experiment_name: paper
trainer:
  max_epochs: 48
  accelerator: auto
warm_epochs: 48
stream:
  pool_batches: 10080
  spp: 8                 # rendered once per bin, so samples cost a share of the pool's time, not of every epoch
model:
  noise_floor: 3.0       # background mean + 3 sigma subtracted before the crop (model.noise_floor)
# The evaluation sets are quick_stream's: they share the dataset name (quick_eval), so their sizes must match.
