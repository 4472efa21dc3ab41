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
what the network sees only by resampling; the added noise and the flips remain. The
default recipe switches all of them off (they gained nothing measurable under that crop,
docs/recognition.md), which lets training use crops made once.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from prlearn.errors import require


@dataclass(frozen=True)
class Augmentation:
    """Random changes of a training batch; all off by default (the ``optim=default`` recipe)."""

    rot90: bool = False                   # random multiples of 90 deg about the boresight
    flip: bool = False                    # mirror half of the images left-right
    shift_px: int = 0                     # uniform integer shift in [-shift_px, shift_px] per axis
    flux_scale: tuple[float, float] = (1.0, 1.0)
    noise_std: float = 0.0                # maximum added noise, as a fraction of each image's peak

    def __post_init__(self) -> None:
        require(self.shift_px >= 0, f"optim.augment.shift_px: must be >= 0, got {self.shift_px}")
        require(0 < self.flux_scale[0] <= self.flux_scale[1], "optim.augment.flux_scale: need 0 < min <= max")
        require(self.noise_std >= 0, "optim.augment.noise_std: must be >= 0")

    @property
    def is_identity(self) -> bool:
        """True when every augmentation is off (images pass unchanged, up to clamping to [0, 1])."""
        return not (self.rot90 or self.flip or self.shift_px or self.noise_std) and tuple(self.flux_scale) == (1.0, 1.0)

    def __call__(self, images: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        n = images.shape[0]
        turns = torch.randint(0, 4, (n,), generator=generator) if self.rot90 else None
        mirrored = torch.rand(n, generator=generator) < 0.5 if self.flip else None
        shifts = (torch.randint(-self.shift_px, self.shift_px + 1, (n, 2), generator=generator)
                  if self.shift_px else None)
        if turns is not None or mirrored is not None or shifts is not None:
            images = move_pixels(images, turns, mirrored, shifts)
        lo, hi = self.flux_scale
        if hi > lo or lo != 1.0:
            images = images * (lo + (hi - lo) * torch.rand(n, 1, 1, 1, generator=generator))
        if self.noise_std:
            peak = images.flatten(1).amax(dim=1).reshape(-1, 1, 1, 1)
            sigma = self.noise_std * torch.rand(n, 1, 1, 1, generator=generator) * peak
            images = images + sigma * torch.randn(images.shape, generator=generator)
        return images.clamp(0.0, 1.0)


def move_pixels(images: torch.Tensor, turns: torch.Tensor | None = None, mirrored: torch.Tensor | None = None,
                shifts: torch.Tensor | None = None) -> torch.Tensor:
    """Images [N, C, H, W], each turned by ``turns[i]`` quarter turns (``torch.rot90`` sense, square images only),
    then mirrored left-right where ``mirrored[i]``, then rolled by ``shifts[i] = (rows, columns)`` pixels
    (``torch.roll`` sense): one pixel permutation per image, applied by a single gather.

    Each output pixel (r, c) is traced back through the moves: the roll to
    (a, b) = ((r - dr) mod H, (c - dc) mod W), the mirror to b -> W - 1 - b, and k quarter turns
    (rot90(x)[a, b] = x[b, H - 1 - a]) to the input pixel number alpha_k a + beta_k b + gamma_k:
    a W + b, (H - 1 - a) + b W, (H - 1 - a) W + (H - 1 - b), a + (H - 1 - b) W for k = 0..3.
    Separable in a and b, so the index is one broadcast sum of a row and a column term per image.
    """
    n, c, h, w = images.shape
    rows = torch.arange(h).expand(n, h)
    cols = torch.arange(w).expand(n, w)
    if shifts is not None:
        rows = (rows - shifts[:, :1]) % h
        cols = (cols - shifts[:, 1:]) % w
    if mirrored is not None:
        cols = torch.where(mirrored.reshape(n, 1), w - 1 - cols, cols)
    if turns is None:
        row_term, col_term = rows * w, cols
    else:
        require(h == w, f"optim.augment.rot90: quarter turns need square images, got {(h, w)}; set rot90=false")
        last = h - 1
        alpha, beta, gamma = (torch.tensor(t)[turns % 4].reshape(n, 1) for t in
                              ((w, -1, -w, 1), (1, w, -1, -w), (0, last, last * (w + 1), last * w)))
        row_term, col_term = alpha * rows, beta * cols + gamma
    index = (row_term[:, :, None] + col_term[:, None, :]).reshape(n, 1, h * w).expand(n, c, h * w)
    return torch.gather(images.reshape(n, c, h * w), 2, index).reshape(n, c, h, w)
