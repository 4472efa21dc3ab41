# python scripts/sfs.py [sfs.objects=[bennu,hubble]] [sfs.views=[1,3,14,50]] [sfs.extent_px=[16,48]]
# Shape from silhouette on rendered catalog objects: IoU and Chamfer versus views and extent (results.csv, PNG).
defaults:
  - paths: default
  - hydra: default
  - _self_

sfs:
  objects: [bennu, itokawa, eros, ryugu, cassini, hubble]
  methods: [sphere, voxel]       # sphere carving (star-shaped) and the voxel visual hull
  views: [1, 3, 14, 30, 50]      # the seed's Fig. 4 progression (1, 3, 14, 50) and the goal's 30
  extent_px: [16, 32, 48]        # apparent bounding-sphere diameter of the silhouettes
  seed: 0
  spp: 16                        # samples per pixel of the coverage masks
  variant: auto
  sphere_subdivisions: 4         # 2,562 carving directions
  radial_steps: 160
  voxel_resolution: 64
  iou_resolution: 96             # voxels across the true bounding diameter for the IoU

task_name: sfs
progress: true
