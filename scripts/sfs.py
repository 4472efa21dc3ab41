"""Shape from silhouette: ``python scripts/sfs.py [sfs.objects=[...]] [sfs.views=[...]] [sfs.extent_px=[...]]``.

Writes ``results.csv`` (object, kind, method, views, extent_px, iou, chamfer), ``iou_vs_views.png``
and ``report.json`` (median IoU per kind, method, extent and number of views) into the run folder.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.config import build
from prlearn.files import write_csv, write_json
from prlearn.shape.study import RESULT_COLUMNS, SfsConfig, median_by, run_sfs
from prlearn.viz.shape import plot_iou_vs_views


@hydra.main(version_base="1.3", config_path="../conf", config_name="sfs")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    c = plain(cfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    config = build(SfsConfig, c["sfs"], "sfs")
    rows = run_sfs(config, c["progress"])
    write_csv(out / "results.csv", rows, RESULT_COLUMNS)
    plot_iou_vs_views(rows, out / "iou_vs_views.png", median_by)
    medians = {f"{kind} {method} {extent:g}px": dict(zip(*median_by(rows, kind, method, extent)))
               for kind in sorted({r["kind"] for r in rows}) for method in config.methods
               for extent in config.extent_px}
    write_json(out / "report.json", {"median_iou": medians})
    for name, values in medians.items():
        print(f"{name}: median IoU " + ", ".join(f"{v} views {iou:.3f}" for v, iou in values.items()))
    print(f"results in {out}")


if __name__ == "__main__":
    main()
