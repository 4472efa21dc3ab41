# The project's recipe (prlearn.learn.module.Recipe): AdamW, one-cycle schedule, outlier exposure.
name: default
optimizer: adamw
lr: 3.0e-3
momentum: 0.9
weight_decay: 1.0e-4
schedule: onecycle
label_smoothing: 0.05
outlier_weight: 0.2      # outlier exposure (Hendrycks et al. 2019) on data.outliers; 0: off (docs/recognition.md)
augment:               # all off: the input normalisation centres, turns, mirrors and peak-normalises the crop,
  rot90: false         # so turns, shifts and flux scaling changed only its resampling, and the added noise
  shift_px: 0          # nothing measurable (bin 0: 92.9 against 93.2 % test, bin 4: 68.9 against 68.1 %,
  flux_scale: [1.0, 1.0]  # docs/recognition.md); without augmentation each image is normalised once, not
  noise_std: 0.0       # every epoch (prlearn.learn.module.RecognizerModule.setup)
