# @package _global_
# The quick recipe on a stored training set: 1,200 views per object and bin rendered to PNG (960 train / 120 val /
# 120 test), into renders/quick, the dataset the COI study also reads. experiment=quick trains on a pool of twice
# these training views instead; docs/recognition.md measures both.
experiment_name: quick_stored
dataset:
  name: quick
  images_per_object_per_bin: 1200  # 960 train / 120 val / 120 test per object and bin
  splits: {train: 0.8, val: 0.1, test: 0.1}
trainer:
  max_epochs: 12                   # bin 0, from scratch (docs/recognition.md: views, then steps, limit accuracy)
warm_epochs: 8                     # bins 1-4 start from the bin before and need fewer
data:
  batch_size: 256                  # 1.27 x the training images/s of 64 on 2 cores (docs/recognition.md, Recipes)
optim:
  optimizer:
    lr: 6.0e-3                     # the recipe's 3e-3 at 64 images a batch, scaled by sqrt(256 / 64)
