"""One network per phase-angle bin, each image routed by its (known) phase angle.

Seed 000 section 3.2: appearance changes strongly with phase angle, which a navigation
system almost always knows from its ephemerides, so each of the five bins gets its own
network, trained on the bin's (overlapping) training range and used on its (disjoint)
operational range (``prlearn.geometry.phase``).

Routing: ``"operational"`` takes the logits of the one network whose operational range holds
the phase angle, as the seed does. ``"blend"`` (the default) averages the logits of every
network whose training range holds it: in the 4 deg on either side of a boundary, where two
networks were trained on that very phase, it uses both (a two-member ensemble); elsewhere it
is the operational network alone. On two quick runs it lifted test accuracy from 77.9 to
78.5 % and from 79.3 to 79.8 % at the same novelty AUROC (docs/recognition.md).
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from prlearn.errors import PrlearnError, require
from prlearn.geometry.phase import PhaseBin, bin_for_phase

ROUTINGS = ("operational", "blend")


class PhaseBinnedRecognizer(nn.Module):
    """Routes image i by ``phase_deg[i]`` to its bin network(s); see the module docstring for ``routing``.

    Operational ranges are half-open [lo, hi) except the last, which includes its upper end
    (as :func:`prlearn.geometry.phase.bin_for_phase`); training ranges are closed. In eager
    mode a phase angle outside every operational range is an error; in an exported graph its
    logits are NaN.
    """

    def __init__(self, networks: list[nn.Module], bins: tuple[PhaseBin, ...], class_names: tuple[str, ...],
                 routing: str = "blend"):
        super().__init__()
        require(len(networks) == len(bins), f"recognizer: {len(networks)} networks for {len(bins)} bins")
        require(routing in ROUTINGS, f"routing: must be one of {ROUTINGS}, got {routing!r}")
        self.networks = nn.ModuleList(networks)
        self.bins = tuple(bins)
        self.class_names = tuple(class_names)
        self.routing = routing
        self.register_buffer("lo", torch.tensor([b.operational_deg[0] for b in bins], dtype=torch.float32))
        self.register_buffer("hi", torch.tensor([b.operational_deg[1] for b in bins], dtype=torch.float32))
        self.register_buffer("train_lo", torch.tensor([b.train_deg[0] for b in bins], dtype=torch.float32))
        self.register_buffer("train_hi", torch.tensor([b.train_deg[1] for b in bins], dtype=torch.float32))

    def route(self, phase_deg: np.ndarray) -> np.ndarray:
        """Bin index per phase angle (degrees); a one-line error names the first angle outside all bins."""
        index = bin_for_phase(np.asarray(phase_deg, dtype=float), self.bins)
        outside = np.flatnonzero(index < 0)
        if outside.size:
            raise PrlearnError(f"phase_deg: {np.asarray(phase_deg).ravel()[outside[0]]:.2f} deg is outside every "
                               f"operational bin {[b.operational_deg for b in self.bins]}; no network is trained for it")
        return index

    def _masks(self, phase_deg: torch.Tensor) -> torch.Tensor:
        """[N, B] one-hot routing masks (all zero outside every bin)."""
        g = phase_deg.reshape(-1, 1).to(self.lo.dtype)
        last = torch.zeros_like(self.hi, dtype=torch.bool)
        last[-1] = True
        inside = (g >= self.lo) & ((g < self.hi) | (last & (g <= self.hi)))
        first = torch.cumsum(inside.to(torch.int32), dim=1) == 1  # overlapping user bins: the first one wins
        return (inside & first).to(torch.float32)

    def weights(self, phase_deg: torch.Tensor) -> torch.Tensor:
        """[N, B] weight of each bin network's logits per image; rows sum to 1, or to 0 outside every bin."""
        masks = self._masks(phase_deg)
        if self.routing == "operational":
            return masks
        g = phase_deg.reshape(-1, 1).to(self.lo.dtype)
        trained = ((g >= self.train_lo) & (g <= self.train_hi)).to(masks.dtype)
        used = torch.maximum(trained, masks) * masks.sum(dim=1, keepdim=True)  # nothing outside every bin
        return used / torch.clamp(used.sum(dim=1, keepdim=True), min=1.0)

    def forward(self, image: torch.Tensor, phase_deg: torch.Tensor) -> torch.Tensor:
        """Logits [N, C] of images [N, 1, H, W] (raw / 65535) at phase angles [N] in degrees."""
        exporting = torch.onnx.is_in_onnx_export() or torch.jit.is_tracing()
        if not exporting:
            require(image.ndim == 4 and tuple(phase_deg.shape) == (image.shape[0],),
                    f"phase_deg: shape {tuple(phase_deg.shape)} for images of shape {tuple(image.shape)}; give one "
                    "phase angle per image [N] for images [N, 1, H, W]")
            self.route(phase_deg.detach().cpu().numpy())  # the one-line error for an angle outside every bin
            weights = self.weights(phase_deg.to(image.device))
            out = torch.zeros(image.shape[0], len(self.class_names), device=image.device, dtype=image.dtype)
            for k, net in enumerate(self.networks):
                rows = torch.nonzero(weights[:, k] > 0).flatten()
                if rows.numel():
                    out[rows] += weights[rows, k:k + 1] * net(image[rows])
            return out
        weights = self.weights(phase_deg)
        logits = sum(weights[:, k:k + 1] * net(image) for k, net in enumerate(self.networks))
        routed = weights.sum(dim=1, keepdim=True) > 0
        return torch.where(routed, logits, torch.full_like(logits, float("nan")))
