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

from prlearn.errors import PrlearnError, first_line, require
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


def image_file(obj: str, bin_index: int, split: str, index: int) -> str:
    """A manifest row's ``file``: where its images lie in each image folder (``docs/datasets.md``)."""
    return f"{obj}/{split}/{obj}_b{bin_index}_{split}_{index:05d}.png"


def expected_rows(config: dict) -> dict[str, int]:
    """Rows per (object, bin) of each split that a dataset's ``config.yaml`` implies: images (a track dataset:
    tracks times frames) per object and bin, split as :meth:`prlearn.render.spec.DatasetSpec.split_counts` does."""
    n = int(config["images_per_object_per_bin"])
    fractions = config["split_fractions"]
    train = round(n * fractions[0])
    val = min(round(n * fractions[1]), n - train)
    frames = int((config.get("tracks") or {}).get("frames", 1))
    return {"train": train * frames, "val": val * frames, "test": (n - train - val) * frames}


def check_manifest(manifest: Manifest, config: dict, where: Path) -> None:
    """The manifest against what the dataset's ``config.yaml`` implies; a one-line error names the first row (its
    line in ``where``) that differs: a number that is not finite, a ``file`` other than the row's own name (no path
    leaves the dataset), a row listed twice, an object the dataset was not rendered for or a label that is another
    object's, and a count per object, bin and split other than the config's (a row lost or added)."""
    damaged = "the manifest is damaged; render the dataset again"
    for name, values in manifest.columns.items():
        if values.dtype.kind == "f":
            _refuse(~np.isfinite(values), where, f"{name} is not a finite number; {damaged}")
    objects, bins, splits, index = (manifest[c] for c in ("object", "bin", "split", "index"))
    names = np.array([image_file(o, b, s, i) for o, b, s, i in zip(objects, bins, splits, index)], dtype=str)
    _refuse(manifest["file"] != names, where, f"file is not the row's own image name; {damaged}")
    _, first, counts = np.unique(manifest["file"], return_index=True, return_counts=True)
    twice = np.zeros(len(manifest), dtype=bool)
    twice[first[counts > 1]] = True
    _refuse(twice, where, f"the row is listed twice; {damaged}")
    known = set(config.get("catalog") or ()) or set(config.get("objects") or ())
    foreign = sorted(set(objects.tolist()) - known) if known else []
    require(not foreign, f"{where}: objects {foreign} are not among those the dataset was rendered for {sorted(known)}")
    pairs = set(zip(objects.tolist(), manifest["label"].tolist()))
    require(len(pairs) == len({o for o, _ in pairs}) == len({lab for _, lab in pairs}),
            f"{where}: labels and objects do not pair one to one ({sorted(pairs)}); {damaged}")
    _check_counts(manifest, config, where)


def _refuse(bad: np.ndarray, where: Path, message: str) -> None:
    """A one-line error naming the first row where ``bad`` holds (its line in the file: the header is line 1)."""
    rows = np.flatnonzero(bad)
    if rows.size:
        raise PrlearnError(f"{where} line {int(rows[0]) + 2}: {message}")


def _check_counts(manifest: Manifest, config: dict, where: Path) -> None:
    if "images_per_object_per_bin" not in config or "split_fractions" not in config:
        return  # a folder written by another tool: nothing to count against
    expected = expected_rows(config)
    bins = [b["index"] for b in config.get("bins", [])] or sorted(set(manifest["bin"].tolist()))
    keys = np.array([f"{o}\0{b}\0{s}" for o, b, s in zip(manifest["object"], manifest["bin"], manifest["split"])])
    found = dict(zip(*np.unique(keys, return_counts=True)))
    for obj in sorted(set(manifest["object"].tolist())):
        for b in bins:
            for split, count in expected.items():
                have = int(found.get(f"{obj}\0{b}\0{split}", 0))
                require(have == count, f"{where}: {have} rows of {obj}, bin {b}, {split} where the dataset's config "
                        f"implies {count}; rows were lost or added, render the dataset again")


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
        try:
            lock = yaml.safe_load(config.read_text()) or {}
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
            raise PrlearnError(f"{config}: unreadable dataset config ({first_line(exc)})") from None
        require(isinstance(lock, dict), f"{config}: not a dataset config (a mapping of the dataset's settings)")
        dataset = cls(path, Manifest(_read_manifest(manifest)), lock)
        check_manifest(dataset.manifest, dataset.config, manifest)
        return dataset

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
