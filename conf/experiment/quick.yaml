# @package _global_
# The main job's default: about 20 min (18-22) on a 2-core CPU for render + train 5 bins + evaluate + export.
experiment_name: quick
dataset:
  name: quick
  images_per_object_per_bin: 800   # 640 train / 80 val / 80 test per object and bin
  splits: {train: 0.8, val: 0.1, test: 0.1}
trainer:
  max_epochs: 8                    # bin 0, from scratch: more views, fewer epochs than 400 x 14 (docs/recognition.md)
warm_epochs: 5                     # bins 1-4 start from the bin before and need fewer (8 + 4 x 5 beat 9 + 4 x 4)
