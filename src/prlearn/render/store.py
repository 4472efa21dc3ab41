"""Reading a stored dataset: the typed manifest and the images, beside their writer ``prlearn.render.dataset``.

Every consumer (training data, the COI study, the contact sheet, the ONNX parity check)
opens a dataset here, so the on-disk format is parsed in one place: the manifest's strings
become typed columns once, and :func:`to_unit` owns the image convention. Needs numpy and
OpenCV only (no Mitsuba): ``import prlearn.render.store`` does not load the renderer.

Image convention: sensor and clean images are 16-bit PNGs; a network or a measurement sees
them as ``value / 65535`` (float32 in [0, 1]).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from prlearn.errors import PrlearnError, require
from prlearn.files import read_png
from prlearn.geometry.camera import PinholeCamera

#: The 16-bit full scale: a stored value v is the unit intensity v / UNIT_SCALE.
UNIT_SCALE = 65535.0
#: Manifest columns every reader relies on.
REQUIRED_COLUMNS = ("file", "object", "label", "kind", "bin", "split", "phase_deg", "extent_px")
#: Column types; any other column is read as float.
TEXT_COLUMNS = ("file", "object", "kind", "split")
INTEGER_COLUMNS = {"label": np.int64, "bin": np.int64, "index": np.int64, "seed": np.uint64,
                   "track": np.int64, "frame": np.int64, "track_seed": np.uint64}
#: Folders of a dataset that hold no sensor images.
NON_SENSOR_FOLDERS = ("clean", "mask", "parts")


def to_unit(images: np.ndarray) -> np.ndarray:
    """Stored uint16 images [..., H, W] -> float32 intensities in [0, 1] (value / 65535)."""
    return images.astype(np.float32) / np.float32(UNIT_SCALE)


@dataclass(frozen=True)
class Manifest:
    """A dataset's manifest as typed columns (numpy arrays of one length); see ``docs/datasets.md``."""

    columns: dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.columns["file"])

    def __getitem__(self, column: str) -> np.ndarray:
        return self.columns[column]

    def __contains__(self, column: str) -> bool:
        return column in self.columns

    def select(self, rows: np.ndarray) -> Manifest:
        """The rows at ``rows`` (a boolean mask or indices), in that order."""
        return Manifest({k: v[rows] for k, v in self.columns.items()})

    def where(self, split: str | None = None, bin_index: int | None = None) -> Manifest:
        """The rows of one split and/or one phase bin (None: any)."""
        keep = np.ones(len(self), dtype=bool)
        if split is not None:
            keep &= self["split"] == split
        if bin_index is not None:
            keep &= self["bin"] == bin_index
        return self.select(keep)

    def class_names(self) -> tuple[str, ...]:
        """Object names in label order: class i of a network trained on this dataset is ``class_names()[i]``."""
        labels, first = np.unique(self["label"], return_index=True)
        return tuple(str(self["object"][i]) for i in first[np.argsort(labels)])


def _typed(name: str, values: tuple[str, ...], where: Path) -> np.ndarray:
    if name in TEXT_COLUMNS:
        return np.array(values, dtype=str)
    try:
        return np.array(values, dtype=INTEGER_COLUMNS.get(name, np.float64))
    except (ValueError, OverflowError):
        raise PrlearnError(f"{where}: column {name!r} holds a value that is not a number") from None


def _read_manifest(manifest: Path) -> dict[str, np.ndarray]:
    """The typed columns of ``manifest``; a one-line error for a file prlearn did not write, or a damaged one."""
    with open(manifest, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        rows = list(reader)
    require(header and rows, f"{manifest}: no rows")
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    require(not missing, f"{manifest}: missing column(s) {missing}; it was not written by prlearn.render")
    ragged = next((i for i, row in enumerate(rows) if len(row) != len(header)), None)
    if ragged is not None:
        raise PrlearnError(f"{manifest}: line {ragged + 2} has {len(rows[ragged])} fields where the header has "
                           f"{len(header)}; the file is damaged, render the dataset again")
    return {name: _typed(name, values, manifest) for name, values in zip(header, zip(*rows))}


@dataclass(frozen=True)
class StoredDataset:
    """A complete dataset folder written by :func:`prlearn.render.render_dataset`."""

    path: Path
    manifest: Manifest
    config: dict

    @classmethod
    def open(cls, path: str | Path) -> StoredDataset:
        """Open and check a dataset folder; a one-line error names what is missing."""
        path = Path(path)
        require(path.is_dir(), f"dataset folder not found: {path} (render it with scripts/render.py)")
        manifest, config = path / "manifest.csv", path / "config.yaml"
        require(config.is_file() and manifest.is_file(),
                f"{path} is not a complete prlearn dataset (no config.yaml or manifest.csv); "
                "render it with scripts/render.py, or finish its shards")
        return cls(path, Manifest(_read_manifest(manifest)), yaml.safe_load(config.read_text()) or {})

    @property
    def sensors(self) -> tuple[str, ...]:
        """The sensor folders present (``crisp``, ``blurry``, ...)."""
        return tuple(sorted(p.name for p in self.path.iterdir() if p.is_dir() and p.name not in NON_SENSOR_FOLDERS))

    def require_sensor(self, sensor: str, field: str = "data.sensors") -> None:
        """A one-line error naming ``field`` when this dataset has no ``sensor`` folder."""
        require((self.path / sensor).is_dir(),
                f"{self.path}: no '{sensor}' sensor folder ({field} names it; the dataset has {list(self.sensors)})")

    def image_path(self, folder: str, file: str) -> Path:
        return self.path / folder / file

    def read(self, folder: str, file: str) -> np.ndarray:
        """One stored image (uint16 [H, W] for sensor and clean images)."""
        return read_png(self.image_path(folder, file))

    def read_unit(self, folder: str, files: np.ndarray) -> np.ndarray:
        """Images [N, 1, H, W] float32 (value / 65535) of these manifest files, in order."""
        return to_unit(np.stack([self.read(folder, f) for f in files]))[:, None]

    def camera(self) -> PinholeCamera:
        """The pinhole camera the dataset was rendered with (its ``config.yaml``)."""
        require("camera" in self.config, f"{self.path / 'config.yaml'}: no camera; not a prlearn dataset")
        return PinholeCamera(**self.config["camera"])
