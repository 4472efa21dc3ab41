"""What ``scripts/render.py`` does: render (a shard of) a dataset and, once complete, its contact sheet."""

from __future__ import annotations

import os
from pathlib import Path

from prlearn.config import dataset_spec
from prlearn.errors import require
from prlearn.render.dataset import RenderReport, render_dataset
from prlearn.schema import check_types
from prlearn.viz import contact_sheet


def run_render(cfg: dict) -> tuple[RenderReport, Path | None]:
    """Render the dataset of ``cfg`` (``shard`` of ``num_shards``); returns the report and the contact sheet
    (None while other shards are missing)."""
    check_types(cfg, {"shard": int, "num_shards": int, "overwrite": bool, "progress": bool, "threads": int | None})
    set_render_threads(cfg.get("threads"))
    report = render_dataset(dataset_spec(cfg), shard=cfg["shard"], num_shards=cfg["num_shards"],
                            overwrite=cfg["overwrite"], progress=cfg["progress"])
    return report, contact_sheet(report.path) if report.complete else None


def set_render_threads(threads: int | None) -> None:
    """Dr.Jit's worker threads for this process; None: the cores it may run on (``os.sched_getaffinity``, which
    a SLURM task's CPU binding or ``taskset`` narrows; Dr.Jit itself would take every core of the machine).
    Shards that share a machine render faster with the cores divided between them (``scripts/bench_shards.py``)."""
    require(threads is None or threads >= 1, f"threads: must be >= 1 (or null for the usable cores), got {threads}")
    import drjit as dr

    wanted = threads or len(os.sched_getaffinity(0))
    if dr.thread_count() != wanted:
        dr.set_thread_count(wanted)
