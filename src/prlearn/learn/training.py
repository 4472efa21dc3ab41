"""Train the bin networks of a run with Lightning, resuming where a run stopped.

Works from a :class:`TrainSettings`, built once from the composed config of
``conf/train.yaml`` by ``prlearn.config.learning.train_settings``. Trainer, callbacks and loggers are
Hydra nodes (``_target_`` plus arguments, ``conf/trainer``, ``conf/callbacks``,
``conf/logger``) built with ``hydra.utils.instantiate`` for each bin, so multi-GPU training is
Lightning's own strategies (``trainer=ddp``) and a new callback or logger is a YAML entry.
The run folder's layout (``prlearn.learn.run``) fixes where checkpoints and logs go: the
``model_checkpoint`` callback always writes ``bin<k>/checkpoints/best.ckpt``, the run's own
:func:`resume_checkpoint` ``last.ckpt``, and each logger's ``save_dir`` is ``bin<k>``.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import hydra
import hydra.errors
import lightning as L
import torch
from lightning.pytorch.callbacks import ModelCheckpoint

from prlearn.errors import PrlearnError, require
from prlearn.files import read_json, write_json
from prlearn.learn.calibration import fit_temperature, nll
from prlearn.learn.checkpoints import load_bin_network, read_checkpoint
from prlearn.learn.data import BinImages, CropSource, RecognitionDataModule
from prlearn.learn.model import ModelConfig
from prlearn.learn.module import Recipe, RecognizerModule
from prlearn.learn.ranks import is_rank_zero
from prlearn.learn.run import bin_dir, calibration_path, checkpoint_path, done_path
from prlearn.learn.stream import StreamDataModule, StreamSettings
from prlearn.render.spec import DatasetSpec
from prlearn.resources import peak_rss_mib
from prlearn.schema import check_types

log = logging.getLogger(__name__)

#: The callback entry that writes the run's checkpoints (``conf/callbacks/default.yaml``).
CHECKPOINT_CALLBACK = "model_checkpoint"


#: Where training images come from: the stored dataset's train split, or views rendered while training.
SOURCES = ("stored", "stream")


@dataclass(frozen=True)
class DataSettings:
    """How a bin's images feed training (the ``data`` group of ``conf/train.yaml``).

    ``source``: ``stored`` trains on the dataset's train split (``sensors``, ``batch_size``);
    ``stream`` on views rendered while training (``prlearn.learn.stream``; the stored dataset
    gives the validation images).
    """

    sensors: tuple[str, ...]
    batch_size: int
    in_memory: str | bool
    num_workers: int
    source: str = "stored"

    def __post_init__(self) -> None:
        require(self.source in SOURCES, f"data.source: must be one of {SOURCES}, got {self.source!r}")
        require(self.sensors, "data.sensors: name at least one sensor folder")
        require(self.in_memory in ("auto", True, False),
                f"data.in_memory: must be auto, true or false, got {self.in_memory!r}")
        require(self.batch_size >= 1, f"data.batch_size: must be >= 1, got {self.batch_size}")
        require(self.num_workers >= 0, f"data.num_workers: must be >= 0, got {self.num_workers}")


@dataclass(frozen=True)
class TrainSettings:
    """Everything training a run needs; ``trainer``, ``callbacks`` and ``loggers`` are Hydra nodes.

    ``outliers``: the outlier-exposure dataset (rendered like ``dataset``, all train split),
    None when ``recipe.outlier_weight`` is 0. ``init_from``: a trained run whose bin k network starts bin k
    (fine-tuning; None: bin 0 from scratch, bin k > 0 from bin k - 1 with ``warm_start``). ``warm_epochs``: epochs
    of a bin that starts from trained weights, either way (None: the trainer's ``max_epochs``, like bin 0).
    """

    dataset: DatasetSpec
    outliers: DatasetSpec | None
    stream: StreamSettings | None  # the streamed views when data.source is stream
    model: ModelConfig
    recipe: Recipe
    data: DataSettings
    trainer: Mapping
    callbacks: Mapping
    loggers: Mapping
    bins: tuple[int, ...]
    seed: int = 0
    warm_start: bool = True
    warm_epochs: int | None = None
    init_from: Path | None = None
    progress: bool = True

    def __post_init__(self) -> None:
        require(self.warm_epochs is None or isinstance(self.warm_epochs, int) and not isinstance(self.warm_epochs, bool)
                and self.warm_epochs > 0, f"warm_epochs: must be a positive integer, got {self.warm_epochs!r}")
        require(CHECKPOINT_CALLBACK in self.callbacks,
                f"callbacks: need a '{CHECKPOINT_CALLBACK}' entry (a ModelCheckpoint: the run's best.ckpt)")
        for name, node in {**self.callbacks, **self.loggers}.items():
            require(isinstance(node, Mapping) and "_target_" in node, f"callbacks/logger '{name}': needs a _target_")
        check_types(self.trainer, {"max_epochs": int | None, "min_epochs": int | None, "log_every_n_steps": int,
                                   "check_val_every_n_epoch": int | None, "num_nodes": int}, "trainer.")
        require((self.stream is not None) == (self.data.source == "stream"),
                "data.source: stream needs the stream settings (and stored needs none)")

    def epochs(self, bin_index: int) -> int | None:
        """``max_epochs`` of one bin: a bin that starts from trained weights trains ``warm_epochs`` when that is set."""
        if self.warm_epochs is not None and (self.init_from is not None or self.warm_start and bin_index > 0):
            return self.warm_epochs
        return self.trainer.get("max_epochs")


def _instantiate(node: Mapping, where: str, **kwargs):
    """``hydra.utils.instantiate(node, **kwargs)`` with a one-line error naming ``where``."""
    try:
        return hydra.utils.instantiate(dict(node), **kwargs)
    except (hydra.errors.InstantiationException, TypeError, ValueError) as exc:
        message = str(exc).splitlines()
        raise PrlearnError(f"{where}: {message[-1] if message else exc}") from None


def resume_checkpoint(folder: Path) -> ModelCheckpoint:
    """The checkpoint a killed fit resumes from: ``checkpoints/last.ckpt``, rewritten after every epoch.

    Lightning's own ``save_last`` writes it only when the monitored metric improves, so a
    kill would lose every epoch since the best one; this one has no monitor and saves each
    epoch (the model, optimiser, scheduler, data order and RNG states, see
    ``RecognizerModule.on_save_checkpoint``).
    """
    return ModelCheckpoint(dirpath=folder / "checkpoints", filename="last", monitor=None, save_top_k=1,
                           enable_version_counter=False)


def build_trainer(settings: TrainSettings, folder: Path, bin_index: int) -> L.Trainer:
    """Bin k's Lightning Trainer: checkpoints and logs in the bin's folder of the run."""
    best = {"dirpath": folder / "checkpoints", "filename": "best", "save_last": False}
    callbacks = [_instantiate(node, f"callbacks.{name}", **(best if name == CHECKPOINT_CALLBACK else {}))
                 for name, node in settings.callbacks.items()]
    callbacks.append(resume_checkpoint(folder))
    loggers = [_instantiate(node, f"logger.{name}", save_dir=folder) for name, node in settings.loggers.items()]
    streamed = {"reload_dataloaders_every_n_epochs": 1} if settings.stream is not None else {}  # new views each epoch
    return _instantiate(settings.trainer, "trainer", default_root_dir=folder, logger=loggers or False,
                        callbacks=callbacks, enable_progress_bar=settings.progress, enable_model_summary=False,
                        max_epochs=settings.epochs(bin_index), **streamed)


def build_datamodule(settings: TrainSettings, bin_index: int, dataset: Path, outliers: Path | None) -> CropSource:
    """Bin k's training and validation data: the stored train split, or the stream."""
    data = settings.data
    if settings.stream is None:
        return RecognitionDataModule(dataset, bin_index, data.sensors, data.batch_size, data.in_memory,
                                     data.num_workers, settings.seed, outliers)
    return StreamDataModule(settings.dataset, dataset, bin_index, settings.stream, data.sensors,
                            num_workers=data.num_workers, seed=settings.seed, outliers=outliers)


def train_bin(settings: TrainSettings, run_dir: Path, bin_index: int, dataset: Path,
              outliers: Path | None = None) -> dict:
    """Train (or resume, or skip when finished) the network of one bin; returns its final metrics.

    ``dataset`` and ``outliers``: the rendered folders of ``settings.dataset`` and ``settings.outliers``.
    """
    done = done_path(run_dir, bin_index)
    if done.is_file():
        if is_rank_zero():
            log.info("bin %d: already trained (%s)", bin_index, done)
        return read_json(done)
    seed = settings.seed
    L.seed_everything(seed + bin_index, workers=True, verbose=False)
    datamodule = build_datamodule(settings, bin_index, dataset, outliers)
    start = time.perf_counter()  # train_seconds: reading the bin's images, then the fit
    datamodule.setup("fit")  # reads the manifest once, for the class names and the images (fit's setup is then a no-op)
    module = RecognizerModule(settings.model.as_dict(), settings.recipe.as_dict(), list(datamodule.class_names),
                              bin_index, seed)
    folder = bin_dir(run_dir, bin_index)
    trainer = build_trainer(settings, folder, bin_index)
    last = checkpoint_path(run_dir, bin_index, "last")
    if last.is_file():
        check_resume_point(last)
    if not last.is_file():  # a resumed fit takes its weights from last.ckpt
        if settings.init_from is not None:
            init_from_run(module, settings.init_from, bin_index, datamodule.class_names)
        elif settings.warm_start and bin_index > 0:
            warm_start(module, run_dir, bin_index)
    # weights_only: a run folder is data; Lightning unpickles last.ckpt with torch's allow-list, never running code
    trainer.fit(module, datamodule=datamodule, ckpt_path=last if last.is_file() else None, weights_only=True)
    seconds = time.perf_counter() - start
    best = checkpoint_path(run_dir, bin_index, "best")
    require(best.is_file(), f"bin {bin_index}: training ended without a checkpoint in {best.parent}")
    best_module = RecognizerModule.load_from_checkpoint(best, map_location="cpu", weights_only=True)
    result = trainer.validate(best_module, datamodule=datamodule, verbose=False)[0]
    metrics = {"bin": bin_index, "val_acc": float(result["val_acc"]), "epochs": trainer.current_epoch,
               "train_seconds": round(seconds, 1), "source": settings.data.source,
               "train_images": datamodule.train_images_per_epoch, "outlier_images": datamodule.outlier_images,
               "threads": torch.get_num_threads(), "peak_rss_mib": peak_rss_mib()}
    metrics["temperature"] = calibrate_bin(run_dir, bin_index, datamodule.val_images, best_module,
                                           write=trainer.is_global_zero)["temperature"]
    if trainer.is_global_zero:
        write_json(done, metrics, durable=True)
    trainer.strategy.barrier("bin done")  # the next bin's warm start reads this bin's files on every rank
    return metrics


def check_resume_point(path: Path) -> None:
    """A one-line error if ``last.ckpt`` is not a checkpoint a fit can resume from (truncated, foreign, empty)."""
    try:
        ok = {"state_dict", "optimizer_states", "loops"} <= set(read_checkpoint(path))
    except PrlearnError:
        ok = False
    require(ok, f"{path}: not a checkpoint this bin can resume from; delete it to train the bin from its start, "
            "or start the run over with overwrite=true")


def calibrate_bin(run_dir: Path, bin_index: int, val: BinImages, best: RecognizerModule, write: bool = True) -> dict:
    """Fit bin k's softmax temperature on its validation images (``prlearn.learn.calibration``) with its
    best network, and save it (``write``: false on data-parallel ranks other than zero)."""
    module = best.cpu().eval()
    images, labels = val.tensors()
    with torch.no_grad():
        logits = torch.cat([module(images[i:i + 512]) for i in range(0, len(images), 512)]).double().numpy()
    labels = labels.numpy()
    temperature = fit_temperature(logits, labels)
    result = {"temperature": temperature, "val_images": len(labels), "val_nll": nll(logits, labels),
              "val_nll_calibrated": nll(logits, labels, temperature)}
    if write:
        write_json(calibration_path(run_dir, bin_index), result)
    return result


def init_from_run(module: RecognizerModule, run: Path, bin_index: int, class_names: tuple[str, ...]) -> None:
    """Start bin k from bin k of another trained run with the same model config and classes (fine-tuning, for
    example on a catalog where a user's own model of an object replaces the built-in of that name)."""
    net, names = load_bin_network(checkpoint_path(run, bin_index), module.model_config, bin_index)
    require(tuple(names) == tuple(class_names), f"init_from: {run} was trained on the objects {list(names)}, this "
            f"run's are {list(class_names)}; fine-tune from a run of the same objects in the same order")
    module.net.load_state_dict(net.state_dict())


def warm_start(module: RecognizerModule, run_dir: Path, bin_index: int) -> None:
    """Start bin k from bin k-1's best weights: neighbouring phase ranges overlap and share most features."""
    previous = checkpoint_path(run_dir, bin_index - 1)
    require(done_path(run_dir, bin_index - 1).is_file() and previous.is_file(),
            f"warm_start: bin {bin_index} starts from bin {bin_index - 1}, which is not trained in {run_dir} yet; "
            "train the bins in order (bin=all, or a sequential multirun) or set warm_start=false")
    checkpoint = read_checkpoint(previous)
    require(isinstance(checkpoint.get("state_dict"), dict), f"{previous}: no state_dict; not a bin checkpoint")
    state = checkpoint["state_dict"]
    module.load_state_dict(state)
