# @package _global_
# The full-size study: every bin trains 48 epochs of 480 batches (1.29 M training images per bin) with randomised
# sensors, on a pool of streamed views (stream.pool_batches): the stream's first 6,720 batches (188,160 views,
# 13,440 per object and bin, 14 x the quick set's training views), rendered once into RAM as crops, so an epoch
# costs the training step alone and each image is seen 3.4 times. Only the validation and test views are stored
# (quick's, by seed). Measured time and figures: docs/recognition.md. A GPU: trainer=gpu render.variant=cuda_ad_rgb.
defaults:
  - quick_stream
experiment_name: paper
trainer:
  max_epochs: 48
  accelerator: auto
warm_epochs: 48
stream:
  pool_batches: 6720
  spp: 8                 # rendered once per bin, so samples cost a share of the pool's time, not of every epoch
# The evaluation sets are quick_stream's: they share the dataset name (quick_eval), so their sizes must match.
