# One GPU (trainer=gpu).
defaults:
  - cpu
accelerator: gpu
