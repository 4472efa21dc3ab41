"""Sensor model: the stage that turns a clean render into what a camera records.

Applied after rendering, so one rendering serves every sensor setting (crisp, blurry, ...):

1. Optics: Gaussian point-spread function of standard deviation ``psf_sigma_px``
   (``scipy.ndimage.gaussian_filter``; zero outside the frame, i.e. ``mode='constant'``;
   :func:`blur_each` gives each image its own width, with the same result).
2. Exposure: electrons e = k * L. With ``exposure='auto'`` k puts the brightest blurred
   pixel at ``peak_fraction`` of the full well (an auto-exposing navigation camera);
   a number is a fixed k in electrons per unit radiance (W m^-2 sr^-1 at unit irradiance).
3. Shot noise: Poisson(e). 4. Read noise: + Normal(0, ``read_noise_e``).
5. Quantisation: DN = round(e / gain + ``bias_dn``), gain = full_well / (2^bits - 1),
   clipped to [0, 2^bits - 1] and stored as uint16.

Noise is drawn from a Generator the caller seeds per image (:func:`sensor_rng`), so a test
set's noise is reproducible.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import correlate1d, gaussian_filter

from prlearn.errors import require
from prlearn.files import check_name


def sensor_rng(seed: int, sensor_name: str, *words: int) -> np.random.Generator:
    """The Generator of one image's noise through the sensor setting ``sensor_name``:
    ``default_rng([seed, *words, crc32(sensor_name)])``; ``words`` keep apart streams that share seeds."""
    return np.random.default_rng([int(seed), *words, zlib.crc32(sensor_name.encode())])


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
        check_name(self.name, f"{where}.name", "sensor name")
        for key in ("psf_sigma_px", "full_well_e", "read_noise_e", "bias_dn"):
            require(math.isfinite(getattr(self, key)), f"{where}.{key} must be a finite number, got {getattr(self, key)}")
        require(self.psf_sigma_px >= 0, f"{where}.psf_sigma_px must be >= 0")
        require(self.full_well_e > 0, f"{where}.full_well_e must be > 0")
        require(self.read_noise_e >= 0, f"{where}.read_noise_e must be >= 0")
        require(self.bias_dn >= 0, f"{where}.bias_dn must be >= 0")
        require(1 <= self.bits <= 16, f"{where}.bits must be in 1..16")
        require(self.exposure == "auto" or (isinstance(self.exposure, (int, float)) and math.isfinite(self.exposure)
                                            and self.exposure > 0),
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
            return blurred * auto_exposure(blurred, self.peak_fraction, self.full_well_e)[:, None, None]
        return blurred * float(self.exposure)

    def apply(self, radiance: np.ndarray, rngs: list[np.random.Generator]) -> np.ndarray:
        """Sensor images (uint16 DN) [N, H, W] from clean radiance [N, H, W], one Generator per image."""
        expected = self.electrons(self.blur(radiance))
        out = np.empty(expected.shape, dtype=np.uint16)
        gain = self.full_well_e / self.max_dn
        for i, rng in enumerate(rngs):
            e = rng.poisson(expected[i]) + rng.normal(0.0, self.read_noise_e, expected[i].shape)
            out[i] = quantise(e, gain, self.bias_dn, self.max_dn)
        return out


def auto_exposure(blurred: np.ndarray, peak_fraction, full_well_e: float) -> np.ndarray:
    """Electrons per unit radiance [N] that put each blurred image's [N, H, W] brightest pixel at
    ``peak_fraction`` (one value, or one per image) of the full well; 0 for an all-dark image."""
    peak = blurred.reshape(len(blurred), -1).max(axis=1)
    return np.where(peak > 0, peak_fraction * full_well_e / np.maximum(peak, 1e-300), 0.0)


def gaussian_kernel(sigma: float, truncate: float = 4.0) -> np.ndarray:
    """The sampled, normalised Gaussian exp(-x^2 / (2 sigma^2)) / sum on x = -r..r, r = int(truncate sigma + 0.5):
    the kernel of ``scipy.ndimage.gaussian_filter`` (symmetric, so correlation and convolution agree)."""
    radius = int(truncate * sigma + 0.5)
    x = np.arange(-radius, radius + 1)
    phi = np.exp(-0.5 / (sigma * sigma) * x**2)
    return phi / phi.sum()


def blur_each(radiance: np.ndarray, sigma: np.ndarray, source: np.ndarray) -> np.ndarray:
    """Images [K, H, W]: image k is ``radiance[source[k]]`` (float64 [N, H, W]) blurred by a Gaussian PSF of
    ``sigma[k]`` px, zero outside the frame.

    Equal to ``gaussian_filter(radiance[source[k]], sigma[k], mode='constant')`` bit for bit
    (the same kernel, correlated along rows and then columns), but computed on the window of
    the source's nonzero pixels grown by the kernel's radius: outside it the result is 0, and
    inside it the pixels left out are zeros, as the constant mode's padding is. An object of
    8-48 px in a larger frame makes the window a small part of it.
    """
    h, w = radiance.shape[1:]
    rows, cols = radiance.any(axis=2), radiance.any(axis=1)
    out = np.zeros((len(source), h, w))
    for k, (i, s) in enumerate(zip(source, sigma)):
        ys, xs = np.flatnonzero(rows[i]), np.flatnonzero(cols[i])
        if not len(ys):
            continue
        if s <= 0:
            out[k] = radiance[i]
            continue
        kernel = gaussian_kernel(float(s))
        r = len(kernel) // 2
        y0, y1, x0, x1 = max(ys[0] - r, 0), min(ys[-1] + r + 1, h), max(xs[0] - r, 0), min(xs[-1] + r + 1, w)
        along_rows = correlate1d(radiance[i, y0:y1, x0:x1], kernel, axis=0, mode="constant")
        out[k, y0:y1, x0:x1] = correlate1d(along_rows, kernel, axis=1, mode="constant")
    return out


def quantise(electrons: np.ndarray, gain: float, bias_dn, max_dn: int) -> np.ndarray:
    """DN = round(e / gain + bias), clipped to [0, max_dn] (float values, ready for uint16)."""
    dn = electrons / gain
    dn += bias_dn
    return np.clip(np.rint(dn, out=dn), 0, max_dn, out=dn)


#: The fields of :class:`SensorRanges` drawn per image, in the order their uniform numbers are drawn.
RANGED = ("psf_sigma_px", "read_noise_e", "peak_fraction", "bias_dn", "background_e")

#: Second entropy word of a randomised sensor's Generator (the view's geometry uses the seed alone).
SENSOR_STREAM = 0x53454E53  # "SENS"
#: Expected electrons below which :meth:`SensorRanges.images` draws exact Poisson shot noise.
POISSON_BELOW = 10.0


@dataclass(frozen=True)
class SensorRanges:
    """Ranges a randomised sensor is drawn from, uniformly and independently per image ([min, max] each).

    ``peak_fraction`` is the auto exposure's level (the brightest blurred pixel at that
    fraction of the full well); ``background_e`` is stray light in electrons per pixel.
    Full well and bit depth stay fixed.
    """

    psf_sigma_px: tuple[float, float] = (0.3, 2.5)
    read_noise_e: tuple[float, float] = (5.0, 60.0)
    peak_fraction: tuple[float, float] = (0.15, 0.95)
    bias_dn: tuple[float, float] = (50.0, 200.0)
    background_e: tuple[float, float] = (0.0, 100.0)
    full_well_e: float = 20000.0
    bits: int = 16

    def __post_init__(self) -> None:
        for name in RANGED:
            lo, hi = getattr(self, name)
            require(0 <= lo <= hi, f"stream.sensors.{name}: need 0 <= min <= max, got [{lo}, {hi}]")
        require(self.peak_fraction[1] <= 1 and self.peak_fraction[0] > 0, "stream.sensors.peak_fraction: must lie in (0, 1]")

    def draw(self, rng: np.random.Generator, count: int) -> dict[str, np.ndarray]:
        """``count`` sensors' parameters (arrays [count] per range field), drawn from ``rng``."""
        u = rng.random((count, len(RANGED)))
        return {name: lo + u[:, k] * (hi - lo) for k, name in enumerate(RANGED) for lo, hi in [getattr(self, name)]}

    def images(self, radiance: np.ndarray, seeds: np.ndarray, draws: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """``draws`` sensor images (uint16 DN) per clean radiance image [N, H, W], at rows i * draws + d, and the
        drawn parameters ([N * draws] each).

        View i's Generator ``default_rng([seeds[i], SENSOR_STREAM])`` (a stream apart from the
        one its geometry is drawn from) draws its images' parameters and noise, so each image
        is reproducible from its view's seed. The stages are
        :class:`SensorModel`'s (PSF, auto exposure, shot and read noise, quantisation) plus
        the stray light; shot noise is Poisson where the expected count is below
        ``POISSON_BELOW`` electrons and its normal approximation N(e, e) above (one draw per
        pixel with the read noise: N(e, e + read^2); the Poisson skewness there is below 0.32,
        under a read noise of at least a few electrons).
        """
        n, h, w = radiance.shape
        rngs = [np.random.default_rng([int(seed), SENSOR_STREAM]) for seed in seeds]
        drawn = [self.draw(rng, draws) for rng in rngs]
        p = {name: np.concatenate([d[name] for d in drawn]) for name in RANGED}
        z = np.concatenate([rng.standard_normal((draws, h, w), dtype=np.float32) for rng in rngs])
        blurred = blur_each(radiance.astype(np.float64), p["psf_sigma_px"], np.arange(n * draws) // draws)
        scale = auto_exposure(blurred, p["peak_fraction"], self.full_well_e)
        e = blurred  # electrons, in place: k L + stray light
        e *= scale[:, None, None]
        e += p["background_e"][:, None, None]
        read = p["read_noise_e"][:, None, None]
        signal = np.sqrt(e + read**2)
        signal *= z
        signal += e  # e + z sqrt(e + read^2)
        for k in np.flatnonzero((e < POISSON_BELOW).any(axis=(1, 2))):
            low = e[k] < POISSON_BELOW
            signal[k][low] = rngs[k // draws].poisson(e[k][low]) + z[k][low] * read[k, 0, 0]
        gain = self.full_well_e / (2**self.bits - 1)
        return quantise(signal, gain, p["bias_dn"][:, None, None], 2**self.bits - 1).astype(np.uint16), p


DEFAULT_SENSORS = (
    SensorModel("crisp", psf_sigma_px=0.5),
    SensorModel("blurry", psf_sigma_px=1.5),
)
