# python scripts/evaluate.py run_dir=RUN [source=checkpoint|onnx] [paths.renders=DIR]; python scripts/export_onnx.py run_dir=RUN
defaults:
  - paths: default
  - override hydra/job_logging: stdout   # nothing written: a mistyped run_dir must not become a folder
  - _self_

run_dir: ???
source: checkpoint     # checkpoint: the best checkpoint per bin; onnx: RUN/onnx/recognizer.onnx
routing: null          # null: the run's (config.yaml); blend | operational (prlearn.learn.recognizer)
progress: true
tracks: null           # changes to the run's track evaluation (the tracks group), e.g. 'tracks={novel_seed: 7007}'
sensor_sweep: null     # changes to the run's eval.sensor_sweep, e.g. 'sensor_sweep={name: sensors_b, seed: 4104}'
overwrite: false       # true: render the test-only sets (extent, novelty, sensor sweep, tracks) again; never the run's own
out: null              # null: RUN/eval; a folder: the report, tables and figures there, RUN/eval left as it is
                       # (e.g. out=RUN/eval_6s with 'tracks={name: sparse, frame_interval_s: 6.0}');
                       # export_onnx.py: null is RUN/onnx, a folder gets the ONNX files instead
members: []            # other runs of the same bins, model and objects (e.g. seed=1): each bin's networks of RUN and
                       # of these averaged, a deep ensemble (prlearn.learn.ensemble); needs out=DIR
paths:
  renders: null        # null: where the run's datasets were rendered (its config.yaml); a folder: datasets there

hydra:
  output_subdir: null  # write nothing beside the run
  run:
    dir: .             # the working directory: Hydra creates nothing (the outputs go to RUN/eval, RUN/onnx)
  job:
    chdir: false
