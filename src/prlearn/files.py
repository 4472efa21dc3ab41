"""Atomic file writing and 16-bit PNG input/output.

Every file prlearn writes goes to a temporary name in the destination folder first and is
then renamed over the target (``os.replace`` is atomic on POSIX), so an interrupted job
never leaves a truncated file under a final name.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

from prlearn.errors import PrlearnError

TMP_SUFFIX = ".tmp"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: Permissions of written files: what ``open()`` would give (mkstemp's own 0600 would hide datasets from co-workers).
FILE_MODE = 0o666 & ~_umask()


@contextlib.contextmanager
def atomic_writer(path: Path, mode: str = "wb"):
    """Open a temporary file beside ``path``; on a clean exit it is renamed over ``path``, else deleted."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=TMP_SUFFIX)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"newline": ""})) as f:
            yield f
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    with atomic_writer(path) as f:
        f.write(data)


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def remove_stale_temporaries(root: Path) -> int:
    """Delete temporary files an interrupted job left under ``root``; returns how many."""
    stale = list(root.rglob(f".*{TMP_SUFFIX}")) if root.exists() else []
    for p in stale:
        p.unlink(missing_ok=True)
    return len(stale)


def png_bytes(image: np.ndarray) -> bytes:
    """PNG encoding of a 2-D uint8 or uint16 greyscale image."""
    if image.dtype == np.uint16:
        pil = Image.fromarray(image)  # mode I;16
    elif image.dtype == np.uint8:
        pil = Image.fromarray(image)  # mode L
    else:
        raise TypeError(f"PNG images must be uint8 or uint16, got {image.dtype}")
    buf = io.BytesIO()
    pil.save(buf, format="PNG", compress_level=1)
    return buf.getvalue()


def write_png(path: Path, image: np.ndarray) -> None:
    """Write a uint8/uint16 greyscale image to ``path`` as PNG, atomically."""
    atomic_write_bytes(path, png_bytes(image))


def read_png(path: Path) -> np.ndarray:
    """Read a greyscale PNG as uint8 or uint16 (16-bit PNGs keep their 16 bits)."""
    try:
        with Image.open(path) as img:
            array = np.asarray(img)
    except (OSError, ValueError) as exc:
        raise PrlearnError(f"cannot read image {path}: {exc}") from None
    return array.astype(np.uint16) if array.dtype.kind in "iu" and array.dtype.itemsize > 1 else array


def write_json(path: Path, value) -> None:
    """Write ``value`` as indented JSON, atomically."""
    atomic_write_text(path, json.dumps(value, indent=2) + "\n")


def write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    """Write dict rows as CSV with a header, atomically."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
