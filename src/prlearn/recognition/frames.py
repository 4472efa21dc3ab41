"""Camera frames from files, in the formats space imagery comes in: 16-bit PNG, FITS and NumPy ``.npy``.

A frame is returned as stored (uint16, or floating point in [0, 1]): :func:`prlearn.recognition.recognizer.unit_images`
owns the conversion. FITS images are read with astropy (its scaling applied: BZERO = 32768 int16 data becomes
uint16); the phase angle may come from a header keyword (:func:`fits_phase`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from prlearn.errors import PrlearnError, first_line, require
from prlearn.files import read_png

PNG_SUFFIXES = (".png",)
FITS_SUFFIXES = (".fits", ".fit", ".fts")
NPY_SUFFIXES = (".npy",)
SUFFIXES = PNG_SUFFIXES + FITS_SUFFIXES + NPY_SUFFIXES


def read_frame(path: Path) -> np.ndarray:
    """One greyscale frame [H, W] of a PNG, FITS or ``.npy`` file; a one-line error naming the file."""
    path = Path(path)
    suffix = path.suffix.lower()
    require(suffix in SUFFIXES, f"{path}: not a frame file (a {'/'.join(SUFFIXES)} file)")
    if suffix in PNG_SUFFIXES:
        image = read_png(path)
    elif suffix in FITS_SUFFIXES:
        image = _fits_image(path)
    else:
        try:
            image = np.load(path, allow_pickle=False)  # a .npy file is data: no pickled objects
        except (OSError, ValueError, EOFError) as exc:
            raise PrlearnError(f"{path}: not a readable .npy array ({first_line(exc)})") from None
    image = np.asarray(image)
    require(image.ndim == 2, f"{path}: a frame of shape {image.shape}; need one greyscale image [H, W]")
    return image


def _open_fits(path: Path):
    from astropy.io import fits

    try:
        return fits.open(path, memmap=False)
    except (OSError, ValueError, TypeError) as exc:
        raise PrlearnError(f"{path}: not a readable FITS file ({first_line(exc)})") from None


def _fits_image(path: Path) -> np.ndarray:
    """The first HDU holding an image (the primary HDU, or the first extension when the primary is empty)."""
    with _open_fits(path) as hdus:
        try:  # the data of a cut file fails only when read
            data = next((np.array(h.data) for h in hdus if h.data is not None and getattr(h.data, "ndim", 0) >= 2), None)
        except (OSError, ValueError, TypeError) as exc:
            raise PrlearnError(f"{path}: damaged FITS image data ({first_line(exc)})") from None
        require(data is not None, f"{path}: no image data in any HDU")
        return data


def fits_phase(path: Path, keyword: str) -> float:
    """The phase angle (degrees) in header ``keyword`` of a FITS file's first HDU holding an image."""
    with _open_fits(path) as hdus:
        header = next((h.header for h in hdus if h.data is not None), hdus[0].header)
        require(keyword in header, f"{path}: no {keyword!r} keyword in the FITS header (phase_key names it)")
        value = header[keyword]
    try:
        return float(value)
    except (TypeError, ValueError):
        raise PrlearnError(f"{path}: header {keyword} = {value!r} is not a phase angle in degrees") from None
