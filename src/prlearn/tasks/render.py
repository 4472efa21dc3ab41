"""What ``scripts/render.py`` does: render (a shard of) a dataset and, once complete, its contact sheet."""

from __future__ import annotations

from pathlib import Path

from prlearn.config import dataset_spec
from prlearn.render.dataset import RenderReport, render_dataset
from prlearn.schema import check_types
from prlearn.viz import contact_sheet


def run_render(cfg: dict) -> tuple[RenderReport, Path | None]:
    """Render the dataset of ``cfg`` (``shard`` of ``num_shards``); returns the report and the contact sheet
    (None while other shards are missing)."""
    check_types(cfg, {"shard": int, "num_shards": int, "overwrite": bool, "progress": bool})
    report = render_dataset(dataset_spec(cfg), shard=cfg["shard"], num_shards=cfg["num_shards"],
                            overwrite=cfg["overwrite"], progress=cfg["progress"])
    return report, contact_sheet(report.path) if report.complete else None
