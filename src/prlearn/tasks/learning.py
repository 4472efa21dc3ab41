"""Train, evaluate and export the phase-binned recogniser; the main job chains the three on one run folder.

Each step reads and writes only the run folder (``prlearn.learn.run``), so ``scripts/train.py``,
``evaluate.py`` and ``export_onnx.py`` chain on one path and ``pipeline.py`` runs all three.
"""

from __future__ import annotations

import logging
from pathlib import Path

from lightning.pytorch.utilities import rank_zero_only

from prlearn.config import dataset_spec, eval_settings, train_settings, with_renders
from prlearn.learn.checkpoints import load_recognizer
from prlearn.learn.evaluation import evaluate_run
from prlearn.learn.export import export_recognizer, parity_images
from prlearn.learn.run import bin_dir, load_run_config, start_run
from prlearn.learn.training import build_trainer, train_bin
from prlearn.render.dataset import ensure_dataset

log = logging.getLogger(__name__)


def run_train(cfg: dict, run_dir: str | Path) -> Path:
    """Train the bins ``cfg['bin']`` selects into ``run_dir`` (rendering the datasets when missing)."""
    run_dir = Path(run_dir)
    settings = train_settings(cfg)  # a config typo fails here, before rendering anything ...
    eval_settings(cfg)  # ... in the evaluation a pipeline runs after training too ...
    for k in settings.bins:  # ... and in the trainer, callbacks and loggers (built again, for real, per bin)
        build_trainer(settings, bin_dir(run_dir, k), k)
    start_run(run_dir, {**cfg, "bin": "all"}, overwrite=cfg.get("overwrite", False))
    dataset = ensure_dataset(settings.dataset, progress=settings.progress)
    outliers = None if settings.outliers is None else ensure_dataset(settings.outliers, progress=settings.progress)
    for k in settings.bins:
        metrics = train_bin(settings, run_dir, k, dataset, outliers)
        if rank_zero_only.rank == 0:
            log.info("bin %d: val accuracy %.4f after %d epochs (%.0f s)", k, metrics["val_acc"], metrics["epochs"],
                     metrics["train_seconds"])
    return run_dir


def run_evaluate(run_dir: str | Path, source: str = "checkpoint", progress: bool = True, routing: str | None = None,
                 renders: str | Path | None = None) -> dict:
    """Evaluate a trained run into ``RUN/eval/`` (``renders``: where its datasets are; None: the run's)."""
    settings = eval_settings(load_run_config(Path(run_dir)), renders)
    return evaluate_run(run_dir, settings, source=source, progress=progress, routing=routing)


def run_export(run_dir: str | Path, routing: str | None = None, renders: str | Path | None = None) -> dict:
    """Export a trained run to ``RUN/onnx/`` (``prlearn.learn.export``), checked on its own test images."""
    run_dir = Path(run_dir)
    cfg = with_renders(load_run_config(run_dir), renders)
    images, phase_deg = parity_images(dataset_spec(cfg).path, cfg["data"]["sensors"][0])
    return export_recognizer(load_recognizer(run_dir, routing), run_dir / "onnx", images, phase_deg)


def run_pipeline(cfg: dict, run_dir: str | Path) -> tuple[Path, dict, dict]:
    """The main job: train every bin, evaluate, export; returns (run folder, evaluation report, export report)."""
    run_dir = run_train(cfg, run_dir)
    report = run_evaluate(run_dir, progress=cfg.get("progress", True))
    return run_dir, report, run_export(run_dir)
