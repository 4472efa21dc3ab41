# @package _global_
# The full-size study (a GPU, or a long CPU run): 10,000 images per object and bin (8,000 for training, 8.3 x the
# quick set's). Sized by measurement (docs/recognition.md, "How many views the goals need"): trained from
# scratch on 8,160 training views per object, bins 4, 2 and 0 reached 85.3, 96.5 and 98.4 % at >= 16 px in 8
# epochs, against 75.4, 89.2 and 95.7 % on the quick set's 960 (bin 4 gains about 3 points per doubling).
# Epochs and batch size are the quick recipe's, as measured. About 700 k renders and 18 GB of PNGs; on the
# 2-core CPU about 40 min of rendering and an hour of training (estimated from the scaling study's times).
experiment_name: paper
dataset:
  name: paper
  images_per_object_per_bin: 10000
render:
  batch_size: 256
data:
  outliers: {images_per_object_per_bin: 100}
trainer:
  max_epochs: 12
  accelerator: auto
warm_epochs: 8
eval:
  extent_sweep: {extent_px: [2, 48], images_per_object_per_bin: 200, seed: 1001}
  novelty: {images_per_object_per_bin: 200, seed: 2002}
