# Data-parallel over trainer.devices GPUs of one node (trainer=ddp trainer.devices=4; trainer.num_nodes for more).
defaults:
  - gpu
devices: 2
strategy: ddp
