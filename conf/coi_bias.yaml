# python scripts/coi_bias.py [dataset.name=NAME dataset.images_per_object_per_bin=N] [study.sensors=[crisp]]
# Writes the sphere curves, the rendered check, the primitive tables and the catalog study into the run folder.
defaults:
  - paths: default
  - hydra: default
  - camera: default
  - bins: seed
  - sensor: default
  - catalog: builtin
  - dataset: default
  - render: default
  - _self_

dataset:                       # the main job's (experiment=quick) dataset: one rendering serves both
  name: quick
  images_per_object_per_bin: 1200
  splits: {train: 0.8, val: 0.1, test: 0.1}

study:
  sensors: [crisp, blurry]
  threshold_sigma: 3.0         # blob pixels: above background + 3 sigma (border median / MAD) ...
  grow_px: 2                   # ... grown by 2 px to keep the PSF wings
  curve_bin_deg: 5.0           # per-object phase curve: medians in 5-deg bins
  attitude_neighbours: 5       # per-object, attitude known: mean of the 5 nearest training attitudes ...
  attitude_window_deg: 6.0     # ... within +-6 deg of phase
  extent_bands_px: [8, 16, 32, 48]

analytic:
  render_check: {phases_deg: [30, 60, 90, 120], size_px: 160, range_over_radius: 1000, spp: 64, variant: auto}
  primitives: {n_attitudes: 1024, resolution: 96, phase_step_deg: 5, max_phase_deg: 175}

task_name: coi_bias
catalog_study: true            # false: only the analytic part (no dataset needed)
progress: true
