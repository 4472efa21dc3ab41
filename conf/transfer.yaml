# python scripts/transfer.py run_dir=RUN catalog.path=FILE [objects=[bennu,dawn]] [images_per_object_per_bin=N] ['tracks={}']
# A trained run on renders of other meshes of its own objects: a user catalog whose entries replace built-ins by name
# (for example real shape models), rendered like the run's dataset; accuracy per object and bin, share flagged novel.
defaults:
  - paths: default
  - hydra: default
  - catalog: builtin   # catalog.path=FILE: the other meshes (prlearn.catalog.user_mesh)
  - _self_

run_dir: ???
objects: []                      # empty: every object of the catalog file that the run knows
images_per_object_per_bin: 40    # test images per object and bin (each rendered with every sensor of the run)
seed: 4004                       # a seed the run's own datasets do not use
min_extent_px: 16.0
overwrite: false                 # true: render the other meshes again (after the catalog file was edited)
tracks: null                     # a mapping: also tracks of the other meshes, sampled and fused as the run's
                                 # evaluation does (RUN/eval/track_fusion.json), with these tracks keys changed:
                                 # 'tracks={}' (the run's own), 'tracks={frame_interval_s: 6.0, name: tracks_6s}'
fusion: null                     # the track_fusion.json to fuse with (null: RUN/eval's); tracks at another cadence
                                 # take the fit made at theirs, e.g. fusion=RUN/eval_6s/track_fusion.json
members: []                     # other runs averaged with run_dir per bin, a deep ensemble (docs/recognition.md,
                                 # "Ensembles of runs"); needs eval_dir, the ensemble's own evaluation
eval_dir: null                   # the evaluation of the networks scored (null: RUN/eval): its report.json gives the
                                 # own-test-accuracy column, its track_fusion.json the fusion unless fusion= says
task_name: transfer
progress: true
