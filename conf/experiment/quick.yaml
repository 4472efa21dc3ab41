# @package _global_
# The main job's default: about 20 min on a 2-core CPU for render + train 5 bins + evaluate + export.
experiment_name: quick
dataset:
  name: quick
  images_per_object_per_bin: 400   # 280 train / 60 val / 60 test per object and bin
trainer:
  max_epochs: 14
