# @package _global_
# The main job: render + train 5 bins + evaluate + export in about 18-24 min on a 2-core CPU (measured times:
# docs/recognition.md). Only the validation and test views are stored (quick_eval, quick_stored's by seed); each bin
# trains on a pool of 26,880 views rendered once into RAM as crops (about a minute a bin), 2 x quick_stored's 13,440
# training views, seen through the test sets' own crisp and blurry sensors; the networks subtract the background's
# noise floor, so a camera with another read noise or exposure reads as the same objects (model.noise_floor).
defaults:
  - quick_stream
experiment_name: quick
stream:
  pool_batches: 240                # 240 batches x 14 objects x 8 views: 26,880 views per bin
  views_per_object: 8              # a batch: 14 objects x 8 views x 2 sensors + 16 outliers = 240 images
  outliers_per_batch: 16           # 6.7 % of a batch, as quick_stored's 1,920 outliers among 28,800 images
  batches_per_epoch: 120           # 28,800 images an epoch: quick_stored's steps per epoch at its batch of 256
  sensor_source: stored            # crisp and blurry (mixed: one of them and a drawn sensor a view; ranges: drawn)
  spp: 16                          # the stored sets' samples per pixel (8 spp: 1 point lower in bin 4, measured)
optim:
  optimizer:
    lr: 6.0e-3                     # the recipe's 3e-3 at 64 images a batch, scaled by sqrt(256 / 64), as quick_stored
model:
  noise_floor: 3.0                 # background mean + 3 sigma subtracted before the crop (0: the quantile alone)
