"""A training run's folder: what lives where, so train, evaluate and export chain on one path.

    RUN/config.yaml                   the composed, resolved configuration of the run
    RUN/bin<k>/checkpoints/best.ckpt  best validation accuracy of bin k (last.ckpt: for resuming)
    RUN/bin<k>/logs/                  CSV (and TensorBoard, if installed) logs
    RUN/bin<k>/done.json              written when bin k finished training (its final metrics)
    RUN/bin<k>/calibration.json       bin k's softmax temperature, fit on its validation split
    RUN/eval/                         report.json, figures and CSVs of scripts/evaluate.py
    RUN/onnx/                         bin<k>.onnx, recognizer.onnx of scripts/export_onnx.py
"""

from __future__ import annotations

from pathlib import Path

import yaml

from prlearn.errors import require
from prlearn.files import atomic_write_text


def bin_dir(run_dir: Path, bin_index: int) -> Path:
    return Path(run_dir) / f"bin{bin_index}"


def checkpoint_path(run_dir: Path, bin_index: int, which: str = "best") -> Path:
    return bin_dir(run_dir, bin_index) / "checkpoints" / f"{which}.ckpt"


def done_path(run_dir: Path, bin_index: int) -> Path:
    return bin_dir(run_dir, bin_index) / "done.json"


def calibration_path(run_dir: Path, bin_index: int) -> Path:
    return bin_dir(run_dir, bin_index) / "calibration.json"


def save_run_config(run_dir: Path, config: dict) -> None:
    atomic_write_text(Path(run_dir) / "config.yaml", yaml.safe_dump(config, sort_keys=False))


def load_run_config(run_dir: Path) -> dict:
    """The configuration a run was trained with; a one-line error if ``run_dir`` is not a training run."""
    path = Path(run_dir) / "config.yaml"
    require(path.is_file(), f"run_dir: {run_dir} is not a training run (no config.yaml); "
            "pass the folder scripts/train.py printed")
    return yaml.safe_load(path.read_text())


def trained_bins(run_dir: Path, num_bins: int) -> list[int]:
    """Bins with a finished training; every bin must be there for a recogniser."""
    done = [k for k in range(num_bins) if done_path(run_dir, k).is_file()]
    missing = sorted(set(range(num_bins)) - set(done))
    require(not missing, f"run_dir: {run_dir} has no finished training for bin(s) {missing}; "
            f"run scripts/train.py hydra.run.dir={run_dir} to resume it")
    return done
