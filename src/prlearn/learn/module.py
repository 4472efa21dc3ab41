"""The LightningModule of one bin network: loss, optimiser, schedule, augmentation, metrics.

Training batches may hold outlier images (label -1, :mod:`prlearn.catalog.outliers`):
with ``outlier_weight`` w > 0 the loss is outlier exposure (Hendrycks, Mazeika and
Dietterich 2019, eq. 1 with the uniform-target cross-entropy of their section 4.2),
CE(known) + w * mean over outliers of [logsumexp(z) - mean(z)], the cross-entropy from
the softmax of logits z to the uniform distribution over the classes.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import lightning as L
import torch
import torchmetrics
from torch import nn

from prlearn.config import build
from prlearn.errors import require
from prlearn.learn.augment import Augmentation
from prlearn.learn.data import RecognitionDataModule
from prlearn.learn.model import FiveConvNet, ModelConfig

OPTIMIZERS = ("sgd", "adamw")
SCHEDULES = ("constant", "onecycle", "cosine")


@dataclass(frozen=True)
class Recipe:
    """How a network is trained (the Hydra ``optim`` group): cross-entropy with this optimiser and schedule.

    The defaults are ``conf/optim/default.yaml``'s (a test keeps them equal) except ``outlier_weight``,
    which needs an outlier dataset.
    """

    name: str = "default"
    optimizer: str = "adamw"
    lr: float = 3e-3
    momentum: float = 0.9          # SGD only
    weight_decay: float = 1e-4
    schedule: str = "onecycle"     # constant | onecycle (peak lr, 20 % warm-up) | cosine
    label_smoothing: float = 0.05
    outlier_weight: float = 0.0    # outlier exposure (0: off; conf/optim/default.yaml sets 0.2 with data.outliers)
    augment: Augmentation = field(default_factory=Augmentation)

    def __post_init__(self) -> None:
        require(self.optimizer in OPTIMIZERS, f"optim.optimizer: must be one of {OPTIMIZERS}, got {self.optimizer!r}")
        require(self.schedule in SCHEDULES, f"optim.schedule: must be one of {SCHEDULES}, got {self.schedule!r}")
        require(self.lr > 0, f"optim.lr: must be > 0, got {self.lr}")
        require(self.outlier_weight >= 0, f"optim.outlier_weight: must be >= 0, got {self.outlier_weight}")

    @classmethod
    def from_dict(cls, values: dict) -> Recipe:
        """From the ``optim`` config group or a checkpoint's stored dict (one-line error on a bad key)."""
        values = dict(values)
        augment = build(Augmentation, values.pop("augment", None) or {}, "optim.augment")
        return build(cls, {**values, "augment": augment}, "optim")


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
        self.train_acc, self.val_acc, self.test_acc = metric(), metric(), metric()
        self._augment_rng = torch.Generator().manual_seed(seed + 7919 * bin_index)
        self._train_on_crops = False  # set in setup(): training batches are crops made once

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return self.net(image.contiguous(memory_format=torch.channels_last))

    def setup(self, stage: str) -> None:
        """With a recipe without augmentation, have a :class:`RecognitionDataModule` serve training crops made once.

        Every epoch would otherwise normalise the same images to the same crops; making them
        once takes the input normalisation out of the training step (1.09-1.26 x faster on a
        2-core CPU at 16 x 16, ``scripts/bench_train.py``). Validation and test still run on
        raw images, end to end.
        """
        datamodule = getattr(self._trainer, "datamodule", None)
        self._train_on_crops = self.recipe.augment.is_identity and isinstance(datamodule, RecognitionDataModule)
        if self._train_on_crops:
            datamodule.normalize = copy.deepcopy(self.net.normalize).cpu()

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
        self.log(f"{stage}_loss", loss, prog_bar=stage != "train", on_epoch=True, on_step=False)
        self.log(f"{stage}_acc", metric, prog_bar=True, on_epoch=True, on_step=False)
        return loss

    def training_step(self, batch, batch_idx):
        return self._step(batch, self.train_acc, "train")

    def validation_step(self, batch, batch_idx):
        self._step(batch, self.val_acc, "val")

    def test_step(self, batch, batch_idx):
        self._step(batch, self.test_acc, "test")

    def make_optimizer(self) -> torch.optim.Optimizer:
        """The recipe's optimiser; AdamW runs its fused kernel (one pass over all parameters, 4 x faster on a CPU)."""
        r = self.recipe
        if r.optimizer == "sgd":
            return torch.optim.SGD(self.parameters(), lr=r.lr, momentum=r.momentum, weight_decay=r.weight_decay)
        fused = all(p.device.type in ("cpu", "cuda") for p in self.parameters())
        return torch.optim.AdamW(self.parameters(), lr=r.lr, weight_decay=r.weight_decay, fused=fused)

    def configure_optimizers(self):
        r = self.recipe
        opt = self.make_optimizer()
        if r.schedule == "constant":
            return opt
        steps = self.trainer.estimated_stepping_batches
        if r.schedule == "onecycle":
            sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=r.lr, total_steps=steps, pct_start=0.2)
        else:
            sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=steps)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}
