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

import re
import shutil
from pathlib import Path

import yaml

from prlearn.errors import PrlearnError, first_line, require
from prlearn.files import atomic_write_text

#: Config entries a resumed run may change: where things are, how they are computed or reported, never what
#: is learned (``trainer.devices`` and the like change the hardware; ``eval``, ``tracks`` and ``logger`` what is reported).
RESUMABLE = ("bin", "overwrite", "progress", "paths", "eval", "tracks", "routing", "logger", "render.batch_size",
             "data.num_workers", "data.in_memory", "trainer.accelerator", "trainer.devices", "trainer.strategy",
             "trainer.num_nodes", "callbacks.model_checkpoint.save_last")
#: What a training run writes into its folder: these files and folders, and per bin ``bin<k>/`` and the lock
#: ``.bin<k>.lock`` (``overwrite=true`` deletes them and nothing else: a user's ``bin_notes.txt`` or ``binaries/``
#: beside them stays).
RUN_FILES, RUN_FOLDERS = ("config.yaml",), ("eval", "onnx")


def run_entries(run_dir: Path) -> list[Path]:
    """The entries of ``run_dir`` that the run itself wrote (:data:`RUN_FILES`, :data:`RUN_FOLDERS`, ``bin<k>/``)."""
    return [e for e in Path(run_dir).iterdir()
            if (e.is_file() and (e.name in RUN_FILES or re.fullmatch(r"\.bin\d+\.lock", e.name)))
            or (e.is_dir() and not e.is_symlink() and (e.name in RUN_FOLDERS or re.fullmatch(r"bin\d+", e.name)))]


def bin_dir(run_dir: Path, bin_index: int) -> Path:
    return Path(run_dir) / f"bin{bin_index}"


def checkpoint_path(run_dir: Path, bin_index: int, which: str = "best") -> Path:
    return bin_dir(run_dir, bin_index) / "checkpoints" / f"{which}.ckpt"


def done_path(run_dir: Path, bin_index: int) -> Path:
    return bin_dir(run_dir, bin_index) / "done.json"


def calibration_path(run_dir: Path, bin_index: int) -> Path:
    return bin_dir(run_dir, bin_index) / "calibration.json"


def eval_dir(run_dir: Path) -> Path:
    """Where ``scripts/evaluate.py`` writes a run's report by default (``out=`` another folder: beside it)."""
    return Path(run_dir) / "eval"


def save_run_config(run_dir: Path, config: dict) -> None:
    atomic_write_text(Path(run_dir) / "config.yaml", yaml.safe_dump(config, sort_keys=False))


def _flat(config: dict, prefix: str = "") -> dict:
    """Nested mappings as one level of dotted keys (``data.batch_size``)."""
    out = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        out.update(_flat(value, f"{name}.") if isinstance(value, dict) and value else {name: value})
    return out


def _resumable(key: str) -> bool:
    return any(key == r or key.startswith(f"{r}.") for r in RESUMABLE)


def config_differences(old: dict, new: dict, defaults: dict | None = None) -> list[str]:
    """The dotted keys in which two run configs differ in what the networks learn (:data:`RESUMABLE` aside).

    A key the old config lacks does not count where the new value is its schema default in
    ``defaults`` (nested like a run config): an option added to the package after a run was
    trained, left at its default, trains what the run trained.
    """
    a, b, d = _flat(old), _flat(new), _flat(defaults or {})
    def same(k: str) -> bool:  # noqa: E306
        return a.get(k, "<absent>") == b.get(k, "<absent>") or (k not in a and k in d and b.get(k) == d[k])
    return sorted(k for k in set(a) | set(b) if not same(k) and not _resumable(k))


def _has_trained(run_dir: Path) -> bool:
    """Whether any bin of the run has a checkpoint or has finished (a run that failed before training binds nothing)."""
    return any(p.is_file() for p in run_dir.glob("bin*/checkpoints/*.ckpt")) or any(run_dir.glob("bin*/done.json"))


def start_run(run_dir: Path, config: dict, overwrite: bool = False, defaults: dict | None = None) -> None:
    """Write the run's ``config.yaml``, or check it against an unfinished run's before resuming that run.

    A run folder trains all its bins with one config: once a bin has a checkpoint, a resumed
    run that differs in what is learned is refused (the one-line error names the keys),
    unless ``overwrite`` deletes the run's own files (:func:`run_entries`) to start over.
    Differences in :data:`RESUMABLE` keys are taken, and the saved config updated to them; a
    run that failed before any training (a typo found while rendering) takes the new config.
    ``defaults``: the schema's defaults (:func:`config_differences`).
    """
    run_dir = Path(run_dir)
    path = run_dir / "config.yaml"
    if overwrite and path.is_file():
        for entry in run_entries(run_dir):
            shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
    if path.is_file() and _has_trained(run_dir):
        try:
            old = yaml.safe_load(path.read_text())
        except (OSError, ValueError, yaml.YAMLError) as exc:
            raise PrlearnError(f"{path}: unreadable run config ({first_line(exc)}); "
                               "use overwrite=true to start the run over") from None
        differing = config_differences(old if isinstance(old, dict) else {}, config, defaults)
        require(not differing, f"run_dir: {run_dir} was trained with another config (differs in: "
                f"{', '.join(differing[:8])}{' ...' if len(differing) > 8 else ''}); resume it with its own "
                "config, or start over with overwrite=true, or choose another hydra.run.dir")
    save_run_config(run_dir, config)


def load_run_config(run_dir: Path) -> dict:
    """The configuration a run was trained with; a one-line error if ``run_dir`` is not a training run."""
    path = Path(run_dir) / "config.yaml"
    require(path.is_file(), f"run_dir: {run_dir} is not a training run (no config.yaml); "
            "pass the folder scripts/train.py printed")
    try:
        config = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise PrlearnError(f"{path}: unreadable run config ({first_line(exc)})") from None
    require(isinstance(config, dict) and isinstance(config.get("bins"), list) and isinstance(config.get("model"), dict),
            f"{path}: not a run config (a mapping with the run's bins and model, as scripts/train.py writes it)")
    return config


def trained_bins(run_dir: Path, num_bins: int) -> list[int]:
    """Bins with a finished training; every bin must be there for a recogniser."""
    done = [k for k in range(num_bins) if done_path(run_dir, k).is_file()]
    missing = sorted(set(range(num_bins)) - set(done))
    require(not missing, f"run_dir: {run_dir} has no finished training for bin(s) {missing}; "
            f"run scripts/train.py hydra.run.dir={run_dir} to resume it")
    return done
