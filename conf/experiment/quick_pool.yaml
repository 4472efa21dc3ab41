# @package _global_
# The quick recipe on a pool of streamed views with randomised sensors: each bin renders the stream's first
# 1,440 batches once (40,320 views at 4 spp, 3 x the quick set's training views per bin) into RAM as crops and
# trains its epochs on them; no training PNG is written. Same epochs and warm start as quick. Measured time,
# accuracy and sensor robustness against quick: docs/recognition.md ("A pool of streamed views").
defaults:
  - quick_stream
experiment_name: quick_pool
stream:
  pool_batches: 1440
