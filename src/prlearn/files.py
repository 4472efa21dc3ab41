"""Atomic file writing and 16-bit PNG input/output.

PNG files are encoded and decoded by OpenCV (libpng): about 1.4 x Pillow's rate on these small 16-bit
images, both ways, and it releases the GIL, so the threads that read a dataset decode on every core
(``scripts/bench_io.py``).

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
import re
import tempfile
from pathlib import Path

import cv2
import numpy as np

from prlearn.errors import PrlearnError, first_line

TMP_SUFFIX = ".tmp"
#: A name that becomes a folder or file-name prefix (an object, a dataset, a sensor setting): letters, digits,
#: ``_``, ``-``, ``.``, starting with a letter or digit, so never empty, absolute, hidden or ``..``.
SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


def check_name(name, field: str, what: str = "name") -> str:
    """``name`` if it is a safe file-name component (:data:`SAFE_NAME`), else a one-line error naming ``field``."""
    if not (isinstance(name, str) and SAFE_NAME.fullmatch(name)):
        raise PrlearnError(f"{field}: {name!r} is not a usable {what} (letters, digits, _ - . only, starting with a "
                           "letter or digit, at most 64 characters): it names folders and files")
    return name


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: Permissions of written files: what ``open()`` would give (mkstemp's own 0600 would hide datasets from co-workers).
FILE_MODE = 0o666 & ~_umask()


@contextlib.contextmanager
def atomic_writer(path: Path, mode: str = "wb", owner: str = "", durable: bool = False):
    """Open a temporary file beside ``path``; on a clean exit it is renamed over ``path``, else deleted.

    ``owner`` tags the temporary name (``.<name>.<owner>.XXXX.tmp``) so a job can later remove
    what it alone left behind (:func:`remove_stale_temporaries`) while another job writes beside
    it. ``durable``: the file's bytes and the rename reach the disk (``fsync`` of the file and
    of its folder) before this returns: for files that declare work complete.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{owner + '.' if owner else ''}",
                               suffix=TMP_SUFFIX)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"newline": ""})) as f:
            yield f
            if durable:
                f.flush()
                os.fsync(f.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    if durable:
        fsync_folder(path.parent)


def fsync_folder(folder: Path) -> None:
    """Make the entries of ``folder`` (new names, renames) durable."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def atomic_write_bytes(path: Path, data: bytes, owner: str = "", durable: bool = False) -> None:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    with atomic_writer(path, owner=owner, durable=durable) as f:
        f.write(data)


def atomic_write_text(path: Path, text: str, owner: str = "", durable: bool = False) -> None:
    atomic_write_bytes(path, text.encode(), owner, durable)


def writable_folder(path: Path, field: str) -> Path:
    """``path`` as a folder this job can write into (made if missing), checked before any work by writing and
    removing a probe file; a one-line error names ``field`` and the path otherwise (read-only, not a folder, full)."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".probe.", suffix=TMP_SUFFIX):
            pass
    except OSError as exc:
        raise PrlearnError(f"{field}: {path} is not a folder this job can write into ({exc.strerror or exc})") from None
    return path


@contextlib.contextmanager
def job_lock(path: Path, what: str):
    """Hold an OS file lock (``flock``) on ``path`` while the block runs: a second job that asks for the same lock
    is refused in one line instead of writing beside the first. The kernel releases the lock when the process
    ends, however it ends (``kill -9`` included), so a dead job's lock never blocks the next."""
    import fcntl

    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise PrlearnError(f"{what}: cannot take the job's lock {path} ({exc.strerror or exc})") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise PrlearnError(f"{what}: another job is at work on it now (it holds {path}); wait for it to finish, "
                           "or give this one another name") from None
    try:
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def remove_stale_temporaries(root: Path, owner: str) -> int:
    """Delete the temporary files a killed job tagged ``owner`` left under ``root``; returns how many.

    Only ``owner``'s: another job (a concurrent render shard) may be writing beside them.
    """
    stale = list(root.rglob(f".*.{owner}.*{TMP_SUFFIX}")) if root.exists() else []
    for p in stale:
        p.unlink(missing_ok=True)
    return len(stale)


#: Every PNG file starts with these eight bytes (PNG specification, section 5.2).
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_bytes(image: np.ndarray) -> bytes:
    """PNG encoding (zlib level 1) of a 2-D uint8 or uint16 greyscale image, or of an [H, W, 3] uint8 RGB one."""
    if image.dtype not in (np.uint8, np.uint16):
        raise TypeError(f"PNG images must be uint8 or uint16, got {image.dtype}")
    rgb = image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    if image.ndim != 2 and not rgb:
        raise TypeError(f"PNG images must be [H, W] greyscale or [H, W, 3] uint8 RGB, got shape {image.shape}")
    ok, encoded = cv2.imencode(".png", image[..., ::-1] if rgb else image, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:
        raise PrlearnError(f"could not encode a {image.shape} {image.dtype} image as PNG")
    return encoded.tobytes()


def write_png(path: Path, image: np.ndarray, owner: str = "") -> None:
    """Write a uint8/uint16 greyscale image to ``path`` as PNG, atomically."""
    atomic_write_bytes(path, png_bytes(image), owner)


def read_png(path: Path) -> np.ndarray:
    """Read a PNG as stored: greyscale as uint8 or uint16 (16-bit PNGs keep their 16 bits), colour as RGB(A)."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise PrlearnError(f"cannot read image {path}: {exc.strerror or exc}") from None
    if not data.startswith(PNG_SIGNATURE):
        raise PrlearnError(f"cannot read image {path}: not a PNG file")
    array = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if array is None:
        raise PrlearnError(f"cannot read image {path}: truncated or corrupt PNG data")
    if array.ndim == 3:  # OpenCV orders colour channels BGR(A)
        array = cv2.cvtColor(array, cv2.COLOR_BGRA2RGBA if array.shape[2] == 4 else cv2.COLOR_BGR2RGB)
    return array


def read_json(path: Path) -> dict:
    """A JSON object from ``path``; a one-line error naming the file when it is not one."""
    try:
        value = json.loads(Path(path).read_bytes())
    except (OSError, ValueError) as exc:
        raise PrlearnError(f"{path}: not a readable JSON file ({first_line(exc)})") from None
    if not isinstance(value, dict):
        raise PrlearnError(f"{path}: expected a JSON object, got {type(value).__name__}")
    return value


def write_json(path: Path, value, durable: bool = False) -> None:
    """Write ``value`` as indented JSON, atomically."""
    atomic_write_text(path, json.dumps(value, indent=2) + "\n", durable=durable)


def write_csv(path: Path, rows: list[dict], columns: list[str], owner: str = "", durable: bool = False) -> None:
    """Write dict rows as CSV with a header, atomically."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buf.getvalue(), owner, durable)


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
