"""Train, evaluate and export the phase-binned recogniser; the main job chains the three on one run folder.

Each step reads and writes only the run folder (``prlearn.learn.run``), so ``scripts/train.py``,
``evaluate.py`` and ``export_onnx.py`` chain on one path and ``pipeline.py`` runs all three.
"""

from __future__ import annotations

import logging
from pathlib import Path

from prlearn.config import dataset_spec, with_renders
from prlearn.config.learning import eval_settings, schema_defaults, train_settings
from prlearn.errors import require
from prlearn.learn.checkpoints import load_recognizer
from prlearn.learn.evaluation import evaluate_run
from prlearn.learn.export import export_recognizer, parity_images
from prlearn.learn.ranks import is_rank_zero, quiet_lightning, quiet_other_ranks, ranks_start_together
from prlearn.learn.run import bin_dir, load_run_config, start_run
from prlearn.learn.training import build_trainer, train_bin
from prlearn.render.dataset import ensure_dataset, wait_for_dataset

log = logging.getLogger(__name__)


def run_train(cfg: dict, run_dir: str | Path) -> Path:
    """Train the bins ``cfg['bin']`` selects into ``run_dir`` (rendering the datasets when missing).

    In a data-parallel job (``trainer.strategy=ddp``) every rank runs this; rank 0 alone
    renders, writes the run's config and reports (``prlearn.learn.ranks``).
    """
    run_dir = Path(run_dir)
    quiet_other_ranks()
    require(not (cfg.get("overwrite") and ranks_start_together()),
            "overwrite: not in a job whose ranks start together (SLURM tasks): the other ranks would read the files "
            "rank 0 deletes; start over in a new run folder (hydra.sweep.dir=...) instead")
    settings = train_settings(cfg)  # a config typo fails here, before rendering anything ...
    eval_settings(cfg)  # ... in the evaluation a pipeline runs after training too ...
    with quiet_lightning():  # ... and in the trainer, callbacks and loggers (built again, for real, per bin)
        for k in settings.bins:
            build_trainer(settings, bin_dir(run_dir, k), k)
    if is_rank_zero():
        start_run(run_dir, {**cfg, "bin": "all"}, overwrite=cfg.get("overwrite", False), defaults=schema_defaults())
    prepare = ensure_dataset if is_rank_zero() else lambda spec, progress: wait_for_dataset(spec)
    dataset = prepare(settings.dataset, progress=settings.progress)
    outliers = None if settings.outliers is None else prepare(settings.outliers, progress=settings.progress)
    for k in settings.bins:
        metrics = train_bin(settings, run_dir, k, dataset, outliers)
        if is_rank_zero():
            log.info("bin %d: val accuracy %.4f after %d epochs (%.0f s)", k, metrics["val_acc"], metrics["epochs"],
                     metrics["train_seconds"])
    return run_dir


def run_evaluate(run_dir: str | Path, source: str = "checkpoint", progress: bool = True, routing: str | None = None,
                 renders: str | Path | None = None, tracks: dict | None = None, overwrite: bool = False) -> dict:
    """Evaluate a trained run into ``RUN/eval/`` (``renders``: where its datasets are; None: the run's;
    ``tracks``: keys of the ``tracks`` group that replace the run's, e.g. another ``novel_seed``;
    ``overwrite``: its test-only sets rendered again, ``prlearn.learn.evaluation.evaluate_run``)."""
    require(isinstance(overwrite, bool), f"overwrite: must be true or false, got {overwrite!r}")
    cfg = load_run_config(Path(run_dir))
    if tracks:
        cfg = {**cfg, "tracks": {**(cfg.get("tracks") or {}), **tracks}}
    settings = eval_settings(cfg, renders)
    return evaluate_run(run_dir, settings, source=source, progress=progress, routing=routing, overwrite=overwrite)


def run_export(run_dir: str | Path, routing: str | None = None, renders: str | Path | None = None) -> dict:
    """Export a trained run to ``RUN/onnx/`` (``prlearn.learn.export``), checked on its own test images."""
    run_dir = Path(run_dir)
    cfg = with_renders(load_run_config(run_dir), renders)
    images, phase_deg = parity_images(dataset_spec(cfg).path, cfg["data"]["sensors"][0])
    return export_recognizer(load_recognizer(run_dir, routing), run_dir / "onnx", images, phase_deg)


def run_pipeline(cfg: dict, run_dir: str | Path) -> tuple[Path, dict | None, dict | None]:
    """The main job: train every bin, evaluate, export; returns (run folder, evaluation report, export report);
    on a data-parallel rank other than zero, only trains (returns None for both reports)."""
    run_dir = run_train(cfg, run_dir)
    if not is_rank_zero():
        return run_dir, None, None
    report = run_evaluate(run_dir, progress=cfg.get("progress", True))
    return run_dir, report, run_export(run_dir)
