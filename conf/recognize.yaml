# python scripts/recognize.py run=RUN_OR_ONNX images=DIR_OR_GLOB (phases=FILE | phase_key=KEYWORD)
# Which object is in each frame, or is it unknown: recognitions.csv in the run folder Hydra prints.
defaults:
  - paths: default
  - hydra: default
  - _self_

run: ???               # a training run folder (its checkpoints and evaluation) or an exported recognizer.onnx
images: ???            # a folder of frames (16-bit PNG, FITS, .npy) or a glob, e.g. 'frames/*.fits'
phases: null           # a CSV of file,phase_deg[,track]: the phase angle of each frame (degrees); a track column
                       # fuses that track's frames into one decision
phase_key: null        # or: the FITS header keyword that holds each frame's phase angle (degrees)
backend: null          # null: torch for a run folder, onnx for an .onnx file; onnx with a run: RUN/onnx/recognizer.onnx
evaluation: null       # the evaluation whose novelty gate and track fusion to use (null: the run's RUN/eval, or the
                       # recognizer.json beside an .onnx file)
batch_size: 256        # frames per network call
threads: null          # CPU threads of the backend (null: its default)
progress: true
task_name: recognize
