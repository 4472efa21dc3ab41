# @package _global_
# The full-size study on streamed views (data.source=stream): every bin trains 48 epochs of 480 batches of fresh
# views (1.29 M training images per bin, about 0.7 x the image steps of the views-scaling study's 8.5 x run,
# docs/recognition.md) with randomised sensors; only the validation and test views are stored (quick's, by seed).
# Sized by the measured streamed epoch on the 2-core CPU (26,880 images in about 28 s): about 1 h 50 min of
# training for the five bins, plus the evaluation renders. A GPU: trainer=gpu render.variant=cuda_ad_rgb.
defaults:
  - quick_stream
experiment_name: paper
trainer:
  max_epochs: 48
  accelerator: auto
warm_epochs: 48
# The evaluation sets are quick_stream's: they share the dataset name (quick_eval), so their sizes must match.
