# python scripts/evaluate.py run_dir=RUN [source=checkpoint|onnx]; python scripts/export_onnx.py run_dir=RUN
run_dir: ???
source: checkpoint     # checkpoint: the best checkpoint per bin; onnx: RUN/onnx/recognizer.onnx
routing: null          # null: the run's (config.yaml); blend | operational (prlearn.learn.recognizer)
progress: true

hydra:
  output_subdir: null  # write nothing beside the run
  run:
    dir: ${run_dir}
  job:
    chdir: false
