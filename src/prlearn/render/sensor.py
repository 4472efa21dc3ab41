"""Sensor model: the stage that turns a clean render into what a camera records.

Applied after rendering, so one rendering serves every sensor setting (crisp, blurry, ...):

1. Optics: Gaussian point-spread function of standard deviation ``psf_sigma_px``
   (``scipy.ndimage.gaussian_filter``; zero outside the frame, i.e. ``mode='constant'``).
2. Exposure: electrons e = k * L. With ``exposure='auto'`` k puts the brightest blurred
   pixel at ``peak_fraction`` of the full well (an auto-exposing navigation camera);
   a number is a fixed k in electrons per unit radiance (W m^-2 sr^-1 at unit irradiance).
3. Shot noise: Poisson(e). 4. Read noise: + Normal(0, ``read_noise_e``).
5. Quantisation: DN = round(e / gain + ``bias_dn``), gain = full_well / (2^bits - 1),
   clipped to [0, 2^bits - 1] and stored as uint16.

Noise is drawn from a Generator the caller seeds per image (see
``prlearn.render.dataset.sensor_rng``), so a test set's noise is reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter

from prlearn.errors import require


@dataclass(frozen=True)
class SensorModel:
    """One sensor setting; see the module docstring for each stage."""

    name: str = "crisp"
    psf_sigma_px: float = 0.5
    full_well_e: float = 20000.0
    read_noise_e: float = 15.0
    bias_dn: float = 100.0
    bits: int = 16
    exposure: float | str = "auto"
    peak_fraction: float = 0.7

    def __post_init__(self) -> None:
        where = f"sensor {self.name!r}"
        require(self.name.isidentifier(), f"{where}: name must be a plain identifier (it names a folder)")
        require(self.psf_sigma_px >= 0, f"{where}.psf_sigma_px must be >= 0")
        require(self.full_well_e > 0, f"{where}.full_well_e must be > 0")
        require(self.read_noise_e >= 0, f"{where}.read_noise_e must be >= 0")
        require(1 <= self.bits <= 16, f"{where}.bits must be in 1..16")
        require(self.exposure == "auto" or (isinstance(self.exposure, (int, float)) and self.exposure > 0),
                f"{where}.exposure must be 'auto' or a positive number")
        require(0 < self.peak_fraction <= 1, f"{where}.peak_fraction must be in (0, 1]")

    @property
    def max_dn(self) -> int:
        return 2**self.bits - 1

    def blur(self, radiance: np.ndarray) -> np.ndarray:
        """Apply the PSF to images [..., H, W] (float)."""
        if self.psf_sigma_px == 0:
            return radiance.astype(np.float64)
        sigma = (0,) * (radiance.ndim - 2) + (self.psf_sigma_px, self.psf_sigma_px)
        return gaussian_filter(radiance.astype(np.float64), sigma, mode="constant")

    def electrons(self, blurred: np.ndarray) -> np.ndarray:
        """Expected electrons per pixel for blurred radiance images [N, H, W]."""
        if self.exposure == "auto":
            peak = blurred.reshape(len(blurred), -1).max(axis=1)
            k = np.where(peak > 0, self.peak_fraction * self.full_well_e / np.maximum(peak, 1e-300), 0.0)
            return blurred * k[:, None, None]
        return blurred * float(self.exposure)

    def apply(self, radiance: np.ndarray, rngs: list[np.random.Generator]) -> np.ndarray:
        """Sensor images (uint16 DN) [N, H, W] from clean radiance [N, H, W], one Generator per image."""
        expected = self.electrons(self.blur(radiance))
        out = np.empty(expected.shape, dtype=np.uint16)
        gain = self.full_well_e / self.max_dn
        for i, rng in enumerate(rngs):
            e = rng.poisson(expected[i]) + rng.normal(0.0, self.read_noise_e, expected[i].shape)
            out[i] = np.clip(np.rint(e / gain + self.bias_dn), 0, self.max_dn)
        return out


DEFAULT_SENSORS = (
    SensorModel("crisp", psf_sigma_px=0.5),
    SensorModel("blurry", psf_sigma_px=1.5),
)
