"""The main job: ``python scripts/pipeline.py [experiment=quick|smoke|paper]``.

Renders the dataset when missing, trains the five bin networks, evaluates them (accuracy
per bin, crisp and blurry, versus extent, novelty) and exports ONNX, all into one run
folder (printed at the end). Same configuration as ``scripts/train.py``.
"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.learn.reporting import summary_lines
from prlearn.tasks.learning import run_pipeline


@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    run_dir, report, exported = run_pipeline(plain(cfg), HydraConfig.get().runtime.output_dir)
    if report is None:  # a data-parallel rank other than zero: rank 0 reports
        return
    print("\n".join(summary_lines(report)))
    print(f"ONNX: {run_dir / 'onnx'} (max |onnxruntime - torch| {exported['max_abs_logit_difference']:.1e}, "
          f"{exported['latency_ms_per_image_1_thread']:.2f} ms per image on one thread)")
    print(f"run folder: {run_dir}")


if __name__ == "__main__":
    main()
