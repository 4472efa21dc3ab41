# python scripts/pose.py [camera.render_width=2048] [scenario.frame_rate_hz=1] [models=[manual,harris3d,harris3d_manual]]
# Seed 001 rebuilt synthetically: render Test I (approach) and Test II (fly-around), track every key-feature model.
defaults:
  - paths: default
  - hydra: default
  - _self_

target:
  path: null                   # null: the procedural DEOS-like mock-up; else a mesh file (e.g. STL) ...
  scale: 1.0                   # ... times this (0.001 for millimetres)
  max_edge_m: 0.025            # mock-up subdivided to edges <= 2.5 cm (about 42k vertices, like the seed's STL)

camera:                        # the seed's WFOV camera (Prosilica GT2050: 47 deg field of view)
  width: 2048
  pixel_pitch_m: 5.5e-6
  focal_length_m: 12.5e-3
  render_width: 1024           # same field of view, fewer pixels (2048 for the full size)

tests: [approach, flyaround]
scenario:                      # shared by both tests (test is set per test)
  frame_rate_hz: 1.0
  duration_s: null             # null: the whole manoeuvre (300 s approach, 126 s fly-around)
  start_range_m: 10.0
  end_range_m: 4.0
  approach_speed_m_s: 0.02
  approach_azimuth_deg: 90.0
  flyaround_range_m: 5.9
  azimuth_path_deg: [86.0, 50.0, 77.0]
  azimuth_rate_deg_s: 0.5
  spin_deg_s: 1.0              # about the principal axis
  sun_world: [0.6, -0.5, 0.6]  # toward the sun, target frame

models: [manual, harris3d, harris3d_manual]   # or paths of saved models (CSV/PLY)
harris:
  radius_m: 0.035              # the seed: 35 mm ...
  threshold: 1.0e-6            # ... and 1e-6

features:
  canny_sigma: 1.5
  hough_threshold: 10
  hough_line_length: 15
  hough_line_gap: 3
  corner_sigma: 1.0
  corner_min_distance: 4
  corner_threshold_rel: 0.02
  subpix_window: 7
  merge_px: 1.5
  seed: 0

tracker:
  gate_px: 12.0
  min_matches: 6
  min_inliers: 5
  ransac_reprojection_px: 3.0
  ransac_iterations: 200
  init_rotation_deg: 2.0       # initialisation (and re-initialisation) from the truth perturbed by this ...
  init_position_fraction: 0.01 # ... and this fraction of the range
  occlusion_tolerance_m: 0.02
  max_jump_deg: 10.0
  max_jump_fraction: 0.1
  passes: 2
  seed: 0

render:
  spp: 4
  variant: auto

task_name: pose
progress: true
