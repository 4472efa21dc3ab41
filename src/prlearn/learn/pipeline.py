"""The main job, step by step: render if needed, train every bin, evaluate, export to ONNX.

Each step reads and writes only the run folder (``prlearn.learn.run``), so the scripts
``train.py``, ``evaluate.py`` and ``export_onnx.py`` chain on one path and
``pipeline.py`` simply runs all three.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from prlearn.config import dataset_spec
from prlearn.learn.evaluation import load_recognizer
from prlearn.learn.export import export_recognizer
from prlearn.learn.run import load_run_config, save_run_config
from prlearn.learn.training import bins_to_train, model_config, outlier_spec, recipe_dict, train_bin
from prlearn.render import ensure_dataset
from prlearn.render.store import StoredDataset


def train_run(cfg: dict, run_dir: str | Path) -> Path:
    """Train the bins ``cfg['bin']`` selects into ``run_dir``; returns the run folder."""
    run_dir = Path(run_dir)
    model_config(cfg), recipe_dict(cfg)  # fail on a config typo before rendering anything
    bins, outliers, progress = bins_to_train(cfg), outlier_spec(cfg), cfg.get("progress", True)
    save_run_config(run_dir, {**cfg, "bin": "all"})
    dataset = ensure_dataset(dataset_spec(cfg), progress=progress)
    outlier_path = None if outliers is None else ensure_dataset(outliers, progress=progress)
    for k in bins:
        metrics = train_bin(cfg, run_dir, k, dataset, progress=progress, outliers=outlier_path)
        print(f"bin {k}: val accuracy {metrics['val_acc']:.4f} after {metrics['epochs']} epochs "
              f"({metrics['train_seconds']:.0f} s)")
    return run_dir


def export_run(run_dir: str | Path, parity_images: int = 64, routing: str | None = None) -> dict:
    """Export a trained run to ``RUN/onnx/`` (see ``prlearn.learn.export``), checked on its test images.

    ``routing``: how ``recognizer.onnx`` combines the bins (None: the run config's).
    """
    run_dir = Path(run_dir)
    cfg = load_run_config(run_dir)
    recognizer = load_recognizer(run_dir, routing)
    store = StoredDataset.open(dataset_spec(cfg).path)  # the run's own dataset: it exists, nothing to render
    test = store.manifest.where("test")
    rows = test.select(np.linspace(0, len(test) - 1, min(parity_images, len(test))).astype(int))
    images = store.read_unit(cfg["data"]["sensors"][0], rows["file"])
    phase_deg = rows["phase_deg"].astype(np.float32)
    return export_recognizer(recognizer, run_dir / "onnx", images, phase_deg)
