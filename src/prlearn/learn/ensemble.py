"""A deep ensemble of one phase bin's networks: several independently trained members, one answer.

Lakshminarayanan, Pritzel & Blundell (2017), "Simple and scalable predictive uncertainty
estimation using deep ensembles": networks trained alike from different random seeds make
partly independent errors, so their combined prediction is more accurate and better
calibrated than any one of them. Here the members are the same bin's networks of several
training runs (``scripts/train.py seed=S``), and they are combined by the mean of their
calibrated logits,

    z(x) = (1 / M) sum_m z_m(x) / T_m,

rather than by the mean of their probabilities: the mean of logits is itself a set of logits,
so the energy novelty score (-logsumexp z) and the track fusion's log-probabilities keep their
meaning (with averaged probabilities the energy would be 0 for every image). Where the members
disagree, their logits partly cancel and the ensemble is less confident.

Every member has the same :class:`ModelConfig`, hence the same input normalisation, so the crop
is made once and classified by each member; an ensemble stands wherever a bin's
:class:`FiveConvNet` does (the phase router, the evaluation, the ONNX export).
"""

from __future__ import annotations

import torch
from torch import nn

from prlearn.errors import require
from prlearn.learn.model import CropClassifier, FiveConvNet


class MemberMean(CropClassifier):
    """The mean of the members' calibrated logits (module docstring); its ``forward`` is a bin network's (NaN
    for an image no member can recognise), and ``config`` and a ``temperature`` of 1 complete the part."""

    def __init__(self, members: list[FiveConvNet]):
        super().__init__()
        require(len(members) >= 1, "ensemble: needs at least one member network")
        configs = {m.config for m in members}
        require(len(configs) == 1, f"ensemble: the members have {len(configs)} different model configs; "
                "an ensemble needs networks of one architecture and input normalisation")
        self.members = nn.ModuleList(members)
        self.config = members[0].config
        self.normalize = members[0].normalize
        self.register_buffer("temperature", torch.ones(()), persistent=False)

    def classify(self, crop: torch.Tensor) -> torch.Tensor:
        """The mean of the members' calibrated logits of crops [N, 1, S, S], divided by ``temperature``."""
        return torch.stack([m.classify(crop) for m in self.members]).mean(dim=0) / self.temperature

    def embed(self, image: torch.Tensor) -> torch.Tensor:
        """The members' last hidden layers side by side [N, M * fc[-1]] (the features novelty detection uses)."""
        crop = self.normalize(image)
        return torch.cat([m.embed_crop(crop) for m in self.members], dim=1)
