# @package _global_
# The quick experiment on streamed training views with randomised sensors (data.source=stream): the stored
# dataset holds only the validation and test views (the same images as experiment=quick_stored's, by seed), so no
# training PNG is written. Same epochs and warm start as quick_stored; see docs/recognition.md for what it costs and gains.
defaults:
  - quick_stored
experiment_name: quick_stream
dataset:
  name: quick_eval
  images_per_object_per_bin: 240   # 120 val / 120 test per object and bin: quick's val and test views
  splits: {train: 0.0, val: 0.5, test: 0.5}
data:
  source: stream
optim:
  optimizer:
    lr: 3.0e-3                     # the recipe's own: a streamed batch is 14 objects x 2 views x 2 sensors + 4 outliers
