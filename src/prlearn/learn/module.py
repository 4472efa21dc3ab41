"""The LightningModule of one bin network: loss, optimiser, schedule, augmentation, metrics.

Training batches may hold outlier images (label -1, :mod:`prlearn.catalog.outliers`):
with ``outlier_weight`` w > 0 the loss is outlier exposure (Hendrycks, Mazeika and
Dietterich 2019, eq. 1 with the uniform-target cross-entropy of their section 4.2),
CE(known) + w * mean over outliers of [logsumexp(z) - mean(z)], the cross-entropy from
the softmax of logits z to the uniform distribution over the classes.
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
from dataclasses import dataclass, field

import hydra
import hydra.errors
import lightning as L
import torch
import torchmetrics
from torch import nn

from prlearn.errors import PrlearnError, first_line, require
from prlearn.learn.augment import Augmentation
from prlearn.learn.data import CropSource
from prlearn.learn.model import FiveConvNet, ModelConfig
from prlearn.schema import build


def _adamw() -> dict:
    # The fused kernel: one pass over all parameters, about 4 x faster than the per-tensor loop on a CPU.
    return {"_target_": "torch.optim.AdamW", "_partial_": True, "lr": 3e-3, "weight_decay": 1e-4, "fused": True}


def _one_cycle() -> dict:
    return {"_target_": "torch.optim.lr_scheduler.OneCycleLR", "_partial_": True, "pct_start": 0.2}


#: Arguments of a scheduler that the training loop fills in when the node leaves them out.
STEPS_ARGUMENTS = ("total_steps", "T_max")


@dataclass(frozen=True)
class Recipe:
    """How a network is trained (the Hydra ``optim`` group): cross-entropy with this optimiser and schedule.

    ``optimizer`` and ``scheduler`` are Hydra nodes (``_target_`` plus keyword arguments,
    ``_partial_: true``), built with ``hydra.utils.instantiate`` when training starts: the
    optimiser is called with the parameters, the scheduler (None: a constant learning rate)
    with the optimiser and, when its signature has them and the node does not set them, the
    number of optimiser steps of the whole fit (``total_steps`` or ``T_max``) and ``max_lr`` =
    the optimiser's ``lr``. The scheduler steps every batch. These defaults are the shipped
    config's (``optim=default``): AdamW and a one-cycle schedule with 20 % warm-up.
    """

    name: str = "default"
    optimizer: dict = field(default_factory=_adamw)
    scheduler: dict | None = field(default_factory=_one_cycle)
    label_smoothing: float = 0.05
    outlier_weight: float = 0.2    # outlier exposure when the batches hold outliers (label -1); 0: off
    augment: Augmentation = field(default_factory=Augmentation)

    def __post_init__(self) -> None:
        for name in ("optimizer", "scheduler"):
            node = getattr(self, name)
            require(node is None and name == "scheduler" or isinstance(node, dict) and "_target_" in node,
                    f"optim.{name}: must be a mapping with a _target_ (a class or function to call)"
                    + (", or null" if name == "scheduler" else ""))
        require(float(self.optimizer.get("lr", 1.0)) > 0, f"optim.optimizer.lr: must be > 0, got {self.optimizer['lr']}")
        require(self.outlier_weight >= 0, f"optim.outlier_weight: must be >= 0, got {self.outlier_weight}")

    @classmethod
    def from_dict(cls, values: dict) -> Recipe:
        """From the ``optim`` config group or a checkpoint's stored dict (one-line error on a bad key)."""
        values = dict(values)
        augment = build(Augmentation, values.pop("augment", None) or {}, "optim.augment")
        return build(cls, {**values, "augment": augment}, "optim")

    def as_dict(self) -> dict:
        return {**dataclasses.asdict(self), "augment": dataclasses.asdict(self.augment)}


def _call(node: dict, where: str, *args, **kwargs):
    """Build ``node`` (``hydra.utils.instantiate``) and call it; a one-line error names ``where``."""
    try:
        return _factory(node, where)(*args, **kwargs)
    except (TypeError, ValueError) as exc:
        raise PrlearnError(f"{where}: {first_line(exc)}") from None


def _factory(node: dict, where: str):
    """The callable a ``_partial_: true`` node describes; a one-line error for a bad ``_target_``."""
    try:
        return hydra.utils.instantiate(node)
    except hydra.errors.InstantiationException as exc:
        raise PrlearnError(f"{where}: {first_line(exc)}") from None


def _loop_arguments(factory, total_steps: int, lr: float) -> dict:
    """The arguments of :attr:`Recipe.scheduler` that the node leaves to the training loop."""
    params = inspect.signature(factory).parameters
    given = getattr(factory, "keywords", {})
    out = {name: total_steps for name in STEPS_ARGUMENTS if name in params and name not in given}
    if "max_lr" in params and "max_lr" not in given:
        out["max_lr"] = lr
    return out


def uniform_cross_entropy(logits: torch.Tensor) -> torch.Tensor:
    """Mean cross-entropy from softmax(logits) [N, C] to the uniform distribution: logsumexp(z) - mean(z)."""
    return (torch.logsumexp(logits, dim=1) - logits.mean(dim=1)).mean()


class RecognizerModule(L.LightningModule):
    """Trains a :class:`FiveConvNet` on one phase bin; hyper-parameters travel in the checkpoint."""

    def __init__(self, model: dict, recipe: dict, class_names: list[str], bin_index: int, seed: int = 0):
        super().__init__()
        self.save_hyperparameters()
        self.model_config = ModelConfig.from_dict(model)
        require(self.model_config.num_classes == len(class_names),
                f"model.num_classes is {self.model_config.num_classes} but the dataset has {len(class_names)} objects")
        self.recipe = Recipe.from_dict(recipe)
        self.net = FiveConvNet(self.model_config).to(memory_format=torch.channels_last)
        self.loss = nn.CrossEntropyLoss(label_smoothing=self.recipe.label_smoothing)
        metric = lambda: torchmetrics.Accuracy(task="multiclass", num_classes=len(class_names))  # noqa: E731
        self.train_acc, self.val_acc = metric(), metric()
        self._augment_rng = torch.Generator().manual_seed(seed + 7919 * bin_index)
        self._train_on_crops = False  # set in setup(): training batches are crops made once

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return self.net(image.contiguous(memory_format=torch.channels_last))

    def setup(self, stage: str) -> None:
        """With a recipe without augmentation, have a :class:`CropSource` data module serve training crops.

        Stored images would otherwise be normalised to the same crops every epoch; making them
        once takes the input normalisation out of the training step (1.09-1.26 x faster on a
        2-core CPU at 16 x 16, ``scripts/bench_train.py``); streamed views are cropped as they
        are rendered. Validation and test still run on raw images, end to end.
        """
        datamodule = getattr(self._trainer, "datamodule", None)
        self._train_on_crops = self.recipe.augment.is_identity and isinstance(datamodule, CropSource)
        if self._train_on_crops:
            datamodule.normalize = copy.deepcopy(self.net.normalize).cpu()

    def on_save_checkpoint(self, checkpoint: dict) -> None:
        """Keep the random states training draws from (dropout: torch's global generator; the augmentation's
        own), so a fit resumed from this checkpoint continues bit for bit."""
        checkpoint["rng"] = {"torch": torch.get_rng_state(), "augment": self._augment_rng.get_state()}

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        rng = checkpoint.get("rng")
        if rng is not None:
            torch.set_rng_state(rng["torch"])
            self._augment_rng.set_state(rng["augment"])

    def on_before_batch_transfer(self, batch, dataloader_idx: int):
        """Augment training batches on the CPU, before they move to the accelerator (seeded, per bin)."""
        images, labels = batch
        if self.trainer is not None and self.trainer.training and not self._train_on_crops:
            images = self.recipe.augment(images, self._augment_rng)
        return images, labels

    def _step(self, batch, metric: torchmetrics.Metric, stage: str) -> torch.Tensor:
        images, labels = batch
        logits = self.net.classify(images) if stage == "train" and self._train_on_crops else self(images)
        known = labels >= 0
        if bool(known.all()):
            loss = self.loss(logits, labels)
        else:  # outlier exposure: outliers (label -1) are pushed toward a uniform softmax
            logits, labels, outliers = logits[known], labels[known], logits[~known]
            loss = self.recipe.outlier_weight * uniform_cross_entropy(outliers)
            if labels.numel():
                loss = loss + self.loss(logits, labels)
        metric(logits, labels)
        # the epoch's mean over every rank (synced once, at the epoch's end); the metric object syncs itself
        self.log(f"{stage}_loss", loss, prog_bar=stage != "train", on_epoch=True, on_step=False, sync_dist=True)
        self.log(f"{stage}_acc", metric, prog_bar=True, on_epoch=True, on_step=False)
        return loss

    def training_step(self, batch, batch_idx):
        return self._step(batch, self.train_acc, "train")

    def validation_step(self, batch, batch_idx):
        self._step(batch, self.val_acc, "val")

    def make_optimizer(self) -> torch.optim.Optimizer:
        """The recipe's optimiser over this module's parameters."""
        return _call(self.recipe.optimizer, "optim.optimizer", self.parameters())

    def configure_optimizers(self):
        opt = self.make_optimizer()
        if self.recipe.scheduler is None:
            return opt
        node, lr = self.recipe.scheduler, opt.param_groups[0]["lr"]
        loop = _loop_arguments(_factory(node, "optim.scheduler"), self.trainer.estimated_stepping_batches, lr)
        sched = _call(node, "optim.scheduler", opt, **loop)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}
