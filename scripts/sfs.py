"""Shape from silhouette: ``python scripts/sfs.py [sfs.objects=[...]] [sfs.views=[...]] [sfs.extent_px=[...]]``.

Writes ``results.csv`` (object, kind, method, views, extent_px, iou, chamfer), ``iou_vs_views.png``
and ``report.json`` (median IoU per kind, method, extent and number of views) into the run folder.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.sfs import run_sfs_study


@hydra.main(version_base="1.3", config_path="../conf", config_name="sfs")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    for name, values in run_sfs_study(plain(cfg), out)["median_iou"].items():
        print(f"{name}: median IoU " + ", ".join(f"{v} views {iou:.3f}" for v, iou in values.items()))
    print(f"results in {out}")


if __name__ == "__main__":
    main()
