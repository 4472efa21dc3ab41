"""Train the bin networks of a run with Lightning, resuming where a run stopped.

Works from the plain composed config of ``conf/train.yaml`` (groups paths, camera, bins,
sensor, catalog, dataset, render, model, optim, plus data, trainer, seed, bin). The
``trainer`` mapping goes to ``lightning.Trainer`` unchanged, so multi-GPU and multi-node
training are Lightning's own strategies (``trainer.accelerator=gpu trainer.devices=4
trainer.strategy=ddp``); CPU is the default.
"""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

import lightning as L
import torch
from lightning.pytorch.callbacks import ModelCheckpoint
from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger

from prlearn.config import dataset_spec
from prlearn.errors import PrlearnError, require
from prlearn.files import write_json
from prlearn.learn.calibration import fit_temperature, nll
from prlearn.learn.data import BinImages, RecognitionDataModule, load_bin
from prlearn.learn.model import ModelConfig
from prlearn.learn.module import Recipe, RecognizerModule
from prlearn.learn.run import bin_dir, calibration_path, checkpoint_path, done_path
from prlearn.render.spec import DatasetSpec
from prlearn.render.store import StoredDataset


def model_config(cfg: dict) -> ModelConfig:
    return ModelConfig.from_dict(cfg["model"])


def recipe_dict(cfg: dict) -> dict:
    """The ``optim`` group, validated (as a plain dict, the form checkpoints store)."""
    Recipe.from_dict(cfg["optim"])
    return dict(cfg["optim"])


def outlier_spec(cfg: dict) -> DatasetSpec | None:
    """The outlier-exposure dataset of a run (``data.outliers``), or None when ``optim.outlier_weight`` is 0.

    Rendered like the run's dataset (same camera, sensors, bins, extents), all images in
    the train split, from the random objects of ``catalog.path: outliers``.
    """
    if not float(cfg["optim"].get("outlier_weight", 0.0)):
        return None
    settings = cfg["data"].get("outliers")
    require(isinstance(settings, dict) and settings,
            "optim.outlier_weight > 0 needs data.outliers: {images_per_object_per_bin: N, seed: S}")
    return dataset_spec(cfg, name=f"{cfg['dataset']['name']}_outliers", splits={"train": 1.0, "val": 0.0, "test": 0.0},
                        objects=[], catalog_path="outliers", **settings)


def _loggers(folder: Path) -> list:
    loggers = [CSVLogger(folder, name="logs", version="")]
    if importlib.util.find_spec("tensorboard") is not None:
        loggers.append(TensorBoardLogger(folder, name="logs", version="tensorboard"))
    return loggers


def trainer_settings(cfg: dict, bin_index: int) -> dict:
    """The ``trainer`` mapping for one bin: a warm-started bin trains ``warm_epochs`` epochs when that is set."""
    settings = dict(cfg["trainer"])
    warm_epochs = cfg.get("warm_epochs")
    if warm_epochs is not None and cfg.get("warm_start", False) and bin_index > 0:
        require(isinstance(warm_epochs, int) and not isinstance(warm_epochs, bool) and warm_epochs > 0,
                f"warm_epochs: must be a positive integer, got {warm_epochs!r}")
        settings["max_epochs"] = warm_epochs
    return settings


def _trainer(cfg: dict, folder: Path, progress: bool, bin_index: int) -> L.Trainer:
    checkpoint = ModelCheckpoint(dirpath=folder / "checkpoints", filename="best", monitor="val_acc", mode="max",
                                 save_last=True)
    try:
        return L.Trainer(default_root_dir=folder, logger=_loggers(folder), callbacks=[checkpoint],
                         enable_progress_bar=progress, enable_model_summary=False, **trainer_settings(cfg, bin_index))
    except (TypeError, ValueError) as exc:  # Lightning's own message names the bad argument
        raise PrlearnError(f"trainer: {exc}".splitlines()[0]) from None


def train_bin(cfg: dict, run_dir: Path, bin_index: int, dataset: Path, progress: bool = True,
              outliers: Path | None = None) -> dict:
    """Train (or resume, or skip when finished) the network of one bin; returns its final metrics.

    ``outliers``: the rendered outlier-exposure dataset (:func:`outlier_spec`), or None.
    """
    done = done_path(run_dir, bin_index)
    sensors = tuple(cfg["data"]["sensors"])
    if done.is_file():
        print(f"bin {bin_index}: already trained ({done})")
        if not calibration_path(run_dir, bin_index).is_file():  # a run from before temperature scaling
            calibrate_bin(run_dir, bin_index, load_bin(dataset, bin_index, "val", sensors))
        return json.loads(done.read_text())
    names = StoredDataset.open(dataset).manifest.class_names()
    seed = int(cfg.get("seed", 0))
    L.seed_everything(seed + bin_index, workers=True, verbose=False)
    data = cfg["data"]
    datamodule = RecognitionDataModule(dataset, bin_index, sensors, int(data["batch_size"]),
                                       data.get("in_memory", "auto"), int(data.get("num_workers", 0)), seed,
                                       outliers)
    module = RecognizerModule(model_config(cfg).as_dict(), recipe_dict(cfg), list(names), bin_index, seed)
    folder = bin_dir(run_dir, bin_index)
    trainer = _trainer(cfg, folder, progress, bin_index)
    last = checkpoint_path(run_dir, bin_index, "last")
    if cfg.get("warm_start", False) and bin_index > 0 and not last.is_file():
        warm_start(module, run_dir, bin_index)
    start = time.perf_counter()
    trainer.fit(module, datamodule=datamodule, ckpt_path=last if last.is_file() else None)
    seconds = time.perf_counter() - start
    best = checkpoint_path(run_dir, bin_index, "best")
    require(best.is_file(), f"bin {bin_index}: training ended without a checkpoint in {best.parent}")
    best_module = RecognizerModule.load_from_checkpoint(best, map_location="cpu")
    result = trainer.validate(best_module, datamodule=datamodule, verbose=False)[0]
    metrics = {"bin": bin_index, "val_acc": float(result["val_acc"]), "epochs": trainer.current_epoch,
               "train_seconds": round(seconds, 1), "train_images": len(datamodule.splits["train"]),
               "outlier_images": len(datamodule.outliers) if datamodule.outliers is not None else 0,
               "threads": torch.get_num_threads()}
    metrics["temperature"] = calibrate_bin(run_dir, bin_index, datamodule.splits["val"], best_module)["temperature"]
    write_json(done, metrics)
    return metrics


def calibrate_bin(run_dir: Path, bin_index: int, val: BinImages, best: RecognizerModule | None = None) -> dict:
    """Fit bin k's softmax temperature on its validation images (``prlearn.learn.calibration``) and save it.

    ``best``: bin k's best network when already loaded, else it is read from its checkpoint.
    """
    if best is None:
        best = RecognizerModule.load_from_checkpoint(checkpoint_path(run_dir, bin_index), map_location="cpu")
    module = best.cpu().eval()
    images, labels = val.tensors()
    with torch.no_grad():
        logits = torch.cat([module(images[i:i + 512]) for i in range(0, len(images), 512)]).double().numpy()
    labels = labels.numpy()
    temperature = fit_temperature(logits, labels)
    result = {"temperature": temperature, "val_images": len(labels), "val_nll": nll(logits, labels),
              "val_nll_calibrated": nll(logits, labels, temperature)}
    write_json(calibration_path(run_dir, bin_index), result)
    return result


def warm_start(module: RecognizerModule, run_dir: Path, bin_index: int) -> None:
    """Start bin k from bin k-1's best weights: neighbouring phase ranges overlap and share most features."""
    previous = checkpoint_path(run_dir, bin_index - 1)
    require(done_path(run_dir, bin_index - 1).is_file() and previous.is_file(),
            f"warm_start: bin {bin_index} starts from bin {bin_index - 1}, which is not trained in {run_dir} yet; "
            "train the bins in order (bin=all, or a sequential multirun) or set warm_start=false")
    state = torch.load(previous, map_location="cpu", weights_only=False)["state_dict"]
    module.load_state_dict(state)


def bins_to_train(cfg: dict) -> list[int]:
    """``bin=all`` (default) or one bin index."""
    num_bins = len(cfg["bins"])
    choice = cfg.get("bin", "all")
    if choice == "all":
        return list(range(num_bins))
    require(isinstance(choice, int) and 0 <= choice < num_bins,
            f"bin: must be 'all' or an index 0..{num_bins - 1}, got {choice!r}")
    return [choice]
