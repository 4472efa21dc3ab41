# Seed 000 section 3.2: cross-entropy, plain SGD (momentum 0), static learning rate 1e-4, no augmentation,
# no outlier exposure.
name: sgd_paper
optimizer: {_target_: torch.optim.SGD, _partial_: true, lr: 1.0e-4, momentum: 0.0, weight_decay: 0.0}
scheduler: null
label_smoothing: 0.0
outlier_weight: 0.0
