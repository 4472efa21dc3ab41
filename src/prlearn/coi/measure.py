"""The measured centre of intensity of a blob, with background subtraction, a threshold and an uncertainty.

Image coordinates (u, v) = (column, row) in pixels, the centre of the top-left pixel at
(0, 0) (DESIGN.md). The estimator is the first moment of the background-subtracted
brightness over the blob's pixels,

    u_c = sum_i u_i b_i / F,   F = sum_i b_i,   b_i = I_i - background,

where the blob is the connected region of pixels above ``threshold_sigma`` noise sigmas
that holds the most flux, grown by ``grow_px`` pixels so that the faint PSF wings (which
carry no bias: blurring preserves the first moment) are kept. Its covariance, for
independent pixel noise of variance sigma_i² = sigma_bg² + max(b_i, 0) / gain (read and
background noise plus shot noise, in DN²), is

    cov(u_c, v_c) = sum_i (u_i - u_c)(v_i - v_c) sigma_i² / F²

(first-order propagation through the ratio).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from prlearn.errors import require

#: Width in pixels of the image border from which the background level and noise are estimated.
BORDER_PX = 2


@dataclass(frozen=True)
class IntensityCentroid:
    """A measured COI: position (u, v) in pixels, its 2x2 covariance (px²), flux (DN) and blob size."""

    uv: np.ndarray
    covariance: np.ndarray
    flux: float
    n_pixels: int
    background: float
    noise_sigma: float

    @property
    def sigma_px(self) -> np.ndarray:
        """One-sigma uncertainty of u and v, pixels."""
        return np.sqrt(np.diag(self.covariance))


def _border(image: np.ndarray) -> np.ndarray:
    b = BORDER_PX
    return np.concatenate([image[:b].ravel(), image[-b:].ravel(), image[b:-b, :b].ravel(), image[b:-b, -b:].ravel()])


def estimate_background(image: np.ndarray) -> tuple[float, float]:
    """Background level (median) and noise sigma (1.4826 x MAD) of the image border, in DN."""
    border = _border(image)
    level = float(np.median(border))
    return level, float(1.4826 * np.median(np.abs(border - level)))


def _check_image(image) -> np.ndarray:
    img = np.asarray(image, dtype=float)
    require(img.ndim == 2, f"image: expected a 2D array [H, W], got shape {img.shape}")
    require(min(img.shape) > 2 * BORDER_PX + 1, f"image: {img.shape} is too small for a border estimate")
    nan = int(np.count_nonzero(~np.isfinite(img)))
    require(nan == 0, f"image: {nan} non-finite (NaN or inf) pixels; mask or repair them first")
    return img


def _blob_mask(signal: np.ndarray, threshold: float, grow_px: int) -> np.ndarray:
    labels, count = ndimage.label(signal > threshold)
    require(count > 0, f"image: no pixel above the threshold ({threshold:.4g} DN over background): "
                       "empty or all-background image")
    flux = ndimage.sum(signal, labels, index=np.arange(1, count + 1))
    mask = labels == (int(np.argmax(flux)) + 1)
    return ndimage.binary_dilation(mask, iterations=grow_px) if grow_px else mask


def center_of_intensity(image, background: float | None = None, noise_sigma: float | None = None,
                        threshold_sigma: float = 3.0, grow_px: int = 2,
                        gain_e_per_dn: float | None = None) -> IntensityCentroid:
    """COI of the brightest blob in ``image`` [H, W] (any units, e.g. DN), with its covariance.

    ``background`` and ``noise_sigma`` default to the median and robust sigma of a
    ``BORDER_PX``-wide image border; ``gain_e_per_dn`` adds shot noise to the covariance.
    Raises a one-line :class:`~prlearn.errors.PrlearnError` for a non-2D image, NaN pixels,
    or an image with nothing above the threshold.
    """
    img = _check_image(image)
    level, sigma = estimate_background(img)
    level = level if background is None else float(background)
    sigma = sigma if noise_sigma is None else float(noise_sigma)
    signal = img - level
    threshold = threshold_sigma * sigma if sigma > 0 else 0.0
    mask = _blob_mask(signal, threshold, grow_px)
    b = signal[mask]
    flux = float(b.sum())
    require(flux > 0, "image: the blob's background-subtracted flux is not positive")
    rows, cols = np.nonzero(mask)
    uv = np.array([np.dot(cols, b), np.dot(rows, b)]) / flux
    variance = sigma**2 + (np.maximum(b, 0) / gain_e_per_dn if gain_e_per_dn else 0.0)
    du, dv = cols - uv[0], rows - uv[1]
    cov = np.array([[np.sum(du * du * variance), np.sum(du * dv * variance)],
                    [np.sum(du * dv * variance), np.sum(dv * dv * variance)]]) / flux**2
    return IntensityCentroid(uv, cov, flux, int(mask.sum()), level, sigma)
