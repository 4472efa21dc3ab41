"""What ``scripts/sfs.py`` writes: shape from silhouette versus views and extent (results.csv, a figure, report.json)."""

from __future__ import annotations

from pathlib import Path

from prlearn.catalog import load_catalog
from prlearn.files import write_csv, write_json
from prlearn.schema import build, defaults_of
from prlearn.shape.study import RESULT_COLUMNS, SfsConfig, median_by, run_sfs
from prlearn.tasks import register_defaults
from prlearn.viz.shape import plot_iou_vs_views


def run_sfs_study(cfg: dict, out: Path) -> dict:
    """Carve every object of ``cfg['sfs']`` from rendered silhouettes; returns the median IoU per case."""
    config = build(SfsConfig, cfg["sfs"], "sfs")
    rows = run_sfs(config, cfg["progress"], load_catalog(cfg["catalog"]["path"]))
    write_csv(out / "results.csv", rows, RESULT_COLUMNS)
    plot_iou_vs_views(rows, out / "iou_vs_views.png", median_by)
    medians = {f"{kind} {method} {extent:g}px": dict(zip(*median_by(rows, kind, method, extent)))
               for kind in sorted({r["kind"] for r in rows}) for method in config.methods
               for extent in config.extent_px}
    report = {"median_iou": medians}
    write_json(out / "report.json", report)
    return report


register_defaults("sfs", {"sfs": defaults_of(SfsConfig())})
