"""Export a trained run to ONNX: ``python scripts/export_onnx.py run_dir=RUN``.

Writes ``RUN/onnx/bin0.onnx`` ... and ``RUN/onnx/recognizer.onnx`` (inputs ``image``
[N,1,H,W] = stored 16-bit image / 65535 and ``phase_deg`` [N]; output ``logits`` [N,C]),
checks onnxruntime against torch on test images and times one-image inference on one thread.
``members=[RUN2,...] out=DIR`` exports the deep ensemble of RUN's bin networks and theirs into DIR instead.
"""

import hydra
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.evaluation import run_export


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    c = plain(cfg)
    report = run_export(c["run_dir"], c["routing"], c["paths"]["renders"], c["members"], c["out"])
    print(f"wrote {len(report['files'])} ONNX files; max |onnxruntime - torch| = "
          f"{report['max_abs_logit_difference']:.2e}; {report['latency_ms_per_image_1_thread']:.2f} ms per image "
          "on one thread")


if __name__ == "__main__":
    main()
