"""Keypoint repeatability study: ``python scripts/repeatability.py [study.trials=N] [study.meshes=[...]]``.

Writes into the Hydra run folder: ``results.csv`` (every mesh x detector x experiment x noise
level x trial x threshold), ``median.csv`` (medians over meshes and trials), the seed's
Fig. 3 as ``repeatability_half_scale.png`` and ``repeatability_edges.png``, a Fig. 2-like
``keypoints.png`` (keypoints as red spheres, diameter = scale) with its ``keypoints.ply``,
and ``report.json``.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.repeatability import run_repeatability_study


@hydra.main(version_base="1.3", config_path="../conf", config_name="repeatability")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    report = run_repeatability_study(plain(cfg), out)
    for name, reason in report["skipped"].items():
        print(f"skipped {name}: {reason}")
    for line in report["headline"]:
        print(line)
    print(f"results in {out}")


if __name__ == "__main__":
    main()
