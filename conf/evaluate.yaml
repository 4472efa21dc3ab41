# python scripts/evaluate.py run_dir=RUN [source=checkpoint|onnx] [paths.renders=DIR]; python scripts/export_onnx.py run_dir=RUN
defaults:
  - paths: default
  - _self_

run_dir: ???
source: checkpoint     # checkpoint: the best checkpoint per bin; onnx: RUN/onnx/recognizer.onnx
routing: null          # null: the run's (config.yaml); blend | operational (prlearn.learn.recognizer)
progress: true
paths:
  renders: null        # null: where the run's datasets were rendered (its config.yaml); a folder: datasets there

hydra:
  output_subdir: null  # write nothing beside the run
  run:
    dir: ${run_dir}
  job:
    chdir: false
