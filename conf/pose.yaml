# python scripts/pose.py [camera.render_width=2048 tracker.gate_px=24] [scenario.frame_rate_hz=1] [models=[manual,harris3d,harris3d_manual]]
# tracker and features settings are in rendered pixels, set for the default 1024 px: scale the gate with the width.
# Seed 001 rebuilt synthetically: render Test I (approach) and Test II (fly-around), track every key-feature model.
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: a user catalog YAML (prlearn.catalog.user_mesh)
  - pose_defaults       # camera, scenario, tracker, features, appearance, detectability: the dataclass defaults (prlearn.tasks.pose)
  - _self_

target:
  object: null                 # null: the procedural DEOS-like mock-up; else a catalog object: built-in, or with
                               # catalog.path=FILE a user mesh (units, size, materials: prlearn.catalog.user_mesh)
  max_edge_m: 0.025            # mock-up subdivided to edges <= 2.5 cm (about 42k vertices, like the seed's STL)
  max_edge_fraction: 0.02      # a catalog object subdivided to edges <= 2 % of its surface radius

tests: [approach, flyaround]
models: [manual, harris3d, harris3d_manual]   # or paths of saved models (CSV/PLY)
harris:
  radius_m: null               # null: the seed's 35 mm on the mock-up, radius_fraction x surface radius on another target
  radius_fraction: 0.04        # (at least 2 mean edges)
  threshold: 1.0e-6            # the seed's

render:
  spp: 4
  variant: auto

task_name: pose
progress: true
