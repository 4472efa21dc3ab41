# python scripts/repeatability.py [study.trials=N] [study.meshes=[bunny,bennu]] [study.operators=[cotangent,mesh]]
# Keypoint repeatability under signal and vertex noise for every LBO (DoG) and Harris3D; the seed's Fig. 3.
defaults:
  - paths: default
  - hydra: default
  - _self_

study:
  meshes: [bunny, bennu, itokawa, cassini, hubble]   # catalog names, or bunny (needs the [bunny] extra)
  operators: [umbrella, cotangent, mesh, mesh_geodesic]
  harris: true                 # Harris3D (PCL semantics) and the Sipiran-Bustos mesh Harris3D, vertex noise only
  levels: [0.1, 0.2, 0.3, 0.4, 0.5]          # signal noise, x std of the mean curvature
  vertex_levels: [0.01, 0.02, 0.05, 0.1, 0.2]  # vertex noise, x mean edge length (one per signal level)
  trials: 2                    # Monte Carlo trials per mesh and noise level
  seed: 0
  max_edge_fraction: 0.06      # catalog meshes subdivided to edges <= 6 % of their bounding radius
  harris_radius_edges: 6.0     # Harris3D radius, in mean edge lengths
  octaves: 4
  levels_per_octave: 3
  contrast: 0.03               # DoG extrema kept above 3 % of the level's robust max |DoG| (99.5th percentile)
  match_count: true            # noisy scenes cut to the model's keypoint count, strongest first

picture:                       # the seed's Fig. 2: keypoints as red spheres (diameter = scale) on the mesh
  mesh: bunny                  # falls back to the first study mesh without pymeshlab
  operator: mesh
  size_px: 512
  spp: 32
  max_keypoints: 300           # the strongest |response| (all are saved to keypoints.ply)
  view: [0.4, 0.3, 1.0]        # camera direction from the mesh centre (mesh frame)
  variant: auto

task_name: repeatability
progress: true
