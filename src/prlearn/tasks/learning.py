"""Train the phase-binned recogniser; the main job chains training, evaluation and export on one run folder.

Each step reads and writes only the run folder (``prlearn.learn.run``), so ``scripts/train.py``,
``evaluate.py`` and ``export_onnx.py`` (``prlearn.tasks.evaluation``) chain on one path and ``pipeline.py``
runs all three. Importing this module registers the learning config groups (``prlearn.config.learning``).
"""

from __future__ import annotations

import contextlib
import logging
from pathlib import Path

from prlearn.config.learning import eval_settings, schema_defaults, train_settings
from prlearn.errors import require
from prlearn.files import job_lock, writable_folder
from prlearn.learn.ranks import is_rank_zero, quiet_lightning, quiet_other_ranks, ranks_start_together
from prlearn.learn.run import bin_dir, start_run
from prlearn.learn.training import build_trainer, train_bin
from prlearn.render.dataset import ensure_dataset, wait_for_dataset
from prlearn.tasks.evaluation import run_evaluate, run_export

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
        writable_folder(run_dir, "hydra.run.dir")  # before rendering or training
        start_run(run_dir, {**cfg, "bin": "all"}, overwrite=cfg.get("overwrite", False), defaults=schema_defaults())
    prepare = ensure_dataset if is_rank_zero() else lambda spec, progress: wait_for_dataset(spec)
    dataset = prepare(settings.dataset, progress=settings.progress)
    outliers = None if settings.outliers is None else prepare(settings.outliers, progress=settings.progress)
    for k in settings.bins:
        with bin_lock(run_dir, k):
            metrics = train_bin(settings, run_dir, k, dataset, outliers)
        if is_rank_zero():
            log.info("bin %d: val accuracy %.4f after %d epochs (%.0f s)", k, metrics["val_acc"], metrics["epochs"],
                     metrics["train_seconds"])
    return run_dir


def bin_lock(run_dir: Path, bin_index: int):
    """The OS lock a job holds on a run's bin while it trains it (rank 0 of a data-parallel job alone): a second job
    training the same bin into the same run folder is refused in one line instead of writing its checkpoints beside
    the first's."""
    if not is_rank_zero():
        return contextlib.nullcontext()
    return job_lock(Path(run_dir) / f".bin{bin_index}.lock", f"hydra.run.dir: bin {bin_index} of {run_dir}")


def run_pipeline(cfg: dict, run_dir: str | Path) -> tuple[Path, dict | None, dict | None]:
    """The main job: train every bin, evaluate, export; returns (run folder, evaluation report, export report);
    on a data-parallel rank other than zero, only trains (returns None for both reports)."""
    run_dir = run_train(cfg, run_dir)
    if not is_rank_zero():
        return run_dir, None, None
    report = run_evaluate(run_dir, progress=cfg.get("progress", True))
    return run_dir, report, run_export(run_dir)
