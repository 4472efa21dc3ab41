"""Batch augmentations that respect the imaging physics of a partially resolved object.

- Rotation about the boresight by multiples of 90 deg: object attitude and sun azimuth
  are uniformly random in the renders, so a rolled image is an equally likely image of
  the same object at the same phase angle (exact on the pixel grid, no resampling).
- Mirror flips (optional): a mirrored view is the view of the mirrored object; most
  spacecraft are close to mirror-symmetric, asteroids are not, so this is a choice. With
  ``model.mirror`` (the default) the network's crop is the same for an image and its
  mirror image, so flips change nothing it sees.
- Integer shifts: the object's offset from the image centre is a nuisance, not identity.
- Flux scaling and added Gaussian noise: exposure and read noise vary between cameras.
All act on images [N, 1, H, W] (raw / 65535) before the network's own normalisation, which
centres, orients and peak-normalises the crop: turns, shifts and flux scaling then change
what the network sees only by resampling; the added noise and the flips remain.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from prlearn.errors import require


@dataclass(frozen=True)
class Augmentation:
    rot90: bool = True
    flip: bool = False                    # mirror half of the images left-right
    shift_px: int = 2                     # uniform integer shift in [-shift_px, shift_px] per axis
    flux_scale: tuple[float, float] = (1.0, 1.0)
    noise_std: float = 0.0                # maximum added noise, as a fraction of each image's peak

    def __post_init__(self) -> None:
        require(self.shift_px >= 0, f"optim.augment.shift_px: must be >= 0, got {self.shift_px}")
        require(0 < self.flux_scale[0] <= self.flux_scale[1], "optim.augment.flux_scale: need 0 < min <= max")
        require(self.noise_std >= 0, "optim.augment.noise_std: must be >= 0")

    def __call__(self, images: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        n = images.shape[0]
        if self.rot90:
            turns = torch.randint(0, 4, (n,), generator=generator)
            images = quarter_turns(images, turns)
        if self.flip:
            mirrored = torch.rand(n, generator=generator) < 0.5
            images = torch.where(mirrored.reshape(-1, 1, 1, 1), torch.flip(images, dims=(3,)), images)
        if self.shift_px:
            shifts = torch.randint(-self.shift_px, self.shift_px + 1, (n, 2), generator=generator)
            images = cyclic_shifts(images, shifts)
        lo, hi = self.flux_scale
        if hi > lo or lo != 1.0:
            images = images * (lo + (hi - lo) * torch.rand(n, 1, 1, 1, generator=generator))
        if self.noise_std:
            peak = images.flatten(1).amax(dim=1).reshape(-1, 1, 1, 1)
            sigma = self.noise_std * torch.rand(n, 1, 1, 1, generator=generator) * peak
            images = images + sigma * torch.randn(images.shape, generator=generator)
        return images.clamp(0.0, 1.0)


def quarter_turns(images: torch.Tensor, turns: torch.Tensor) -> torch.Tensor:
    """Image i of square images [N, C, H, H] turned by ``turns[i]`` quarter turns (``torch.rot90`` sense), no loop."""
    require(images.shape[2] == images.shape[3],
            f"optim.augment.rot90: quarter turns need square images, got {tuple(images.shape[2:])}; set rot90=false")
    candidates = torch.stack([torch.rot90(images, k, dims=(2, 3)) for k in range(4)])
    return candidates[turns, torch.arange(images.shape[0])]


def cyclic_shifts(images: torch.Tensor, shifts: torch.Tensor) -> torch.Tensor:
    """Image i of [N, C, H, W] rolled by ``shifts[i] = (rows, columns)`` pixels (``torch.roll`` sense), by gathering."""
    n, c, h, w = images.shape
    rows = (torch.arange(h)[None, :] - shifts[:, :1]) % h  # [N, H]
    cols = (torch.arange(w)[None, :] - shifts[:, 1:]) % w  # [N, W]
    index = (rows[:, :, None] * w + cols[:, None, :]).reshape(n, 1, h * w).expand(n, c, h * w)
    return torch.gather(images.reshape(n, c, h * w), 2, index).reshape(n, c, h, w)
