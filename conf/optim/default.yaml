# The project's recipe (prlearn.learn.module.Recipe): AdamW, one-cycle schedule, physical augmentations.
name: default
optimizer: adamw
lr: 3.0e-3
momentum: 0.9
weight_decay: 1.0e-4
schedule: onecycle
label_smoothing: 0.05
outlier_weight: 0.2      # outlier exposure (Hendrycks et al. 2019) on data.outliers; 0: off (docs/recognition.md)
augment:
  rot90: true          # roll about the boresight by multiples of 90 deg
  shift_px: 2
  flux_scale: [0.8, 1.2]
  noise_std: 0.01      # added Gaussian noise, up to this fraction of the image peak
