# python scripts/pose.py [camera.render_width=2048 tracker.gate_px=24] [scenario.frame_rate_hz=1] [models=[manual,harris3d,harris3d_manual]]
# tracker and features settings are in rendered pixels, set for the default 1024 px: scale the gate with the width.
# Seed 001 rebuilt synthetically: render Test I (approach) and Test II (fly-around), track every key-feature model.
defaults:
  - paths: default
  - hydra: default
  - pose_defaults       # camera, scenario, tracker, features: the dataclass defaults (prlearn.tasks.pose)
  - _self_

target:
  path: null                   # null: the procedural DEOS-like mock-up; else a mesh file (e.g. STL) ...
  scale: 1.0                   # ... times this (0.001 for millimetres)
  max_edge_m: 0.025            # mock-up subdivided to edges <= 2.5 cm (about 42k vertices, like the seed's STL)

tests: [approach, flyaround]
models: [manual, harris3d, harris3d_manual]   # or paths of saved models (CSV/PLY)
harris:
  radius_m: 0.035              # the seed: 35 mm ...
  threshold: 1.0e-6            # ... and 1e-6

render:
  spp: 4
  variant: auto

task_name: pose
progress: true
