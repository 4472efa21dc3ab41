# Seed 000 section 3.2: cross-entropy, plain SGD (momentum 0), static learning rate 1e-4, no augmentation.
name: sgd_paper
optimizer: sgd
lr: 1.0e-4
momentum: 0.0
weight_decay: 0.0
schedule: constant
label_smoothing: 0.0
outlier_weight: 0.0    # no outlier exposure in the seed recipe
augment:
  rot90: false
  shift_px: 0
  flux_scale: [1.0, 1.0]
  noise_std: 0.0
