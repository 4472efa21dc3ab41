"""What a dataset is: the validated, plain-value description a render job works from.

Every check runs before any rendering starts, so a typo fails in a second, not after
minutes of rendering. ``DatasetSpec.lock()`` is the part of the spec that determines the
bytes on disk; an existing dataset is only resumed under an identical lock.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from prlearn.errors import require
from prlearn.files import check_name
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import SEED_BINS, PhaseBin
from prlearn.render.sensor import DEFAULT_SENSORS, SensorModel
from prlearn.render.tracks import TrackSampling

SPLITS = ("train", "val", "test")


#: A dataset's images per object and bin at most (the manifest and the plan of chunks are held in memory).
MAX_IMAGES_PER_OBJECT_PER_BIN = 10_000_000


@dataclass(frozen=True)
class DatasetSpec:
    """A dataset: which objects, how many images per object and bin, how views and images are made.

    ``tracks``: None for independent views; a :class:`prlearn.render.tracks.TrackSampling` makes a
    track dataset, whose unit is a track of ``tracks.frames`` correlated frames:
    ``images_per_object_per_bin`` and the split fractions then count tracks, and every split's tracks
    stay in their bin's operational phase range (a track is for testing a recogniser).
    """

    name: str = "default"
    root: Path = Path("renders")
    objects: tuple[str, ...] = ()  # empty: the whole catalog
    catalog_path: str | None = None
    images_per_object_per_bin: int = 40
    split_fractions: tuple[float, float, float] = (0.7, 0.15, 0.15)
    bins: tuple[PhaseBin, ...] = SEED_BINS
    extent_px: tuple[float, float] = (8.0, 48.0)
    max_offset_px: float = 4.0
    camera: PinholeCamera = field(default_factory=PinholeCamera)
    sensors: tuple[SensorModel, ...] = DEFAULT_SENSORS
    spp: int = 16
    seed: int = 0
    variant: str = "auto"
    batch_size: int = 128
    tracks: TrackSampling | None = None

    def __post_init__(self) -> None:
        check_name(self.name, "dataset.name", "folder name")
        require(self.images_per_object_per_bin >= 1,
                f"dataset.images_per_object_per_bin: must be >= 1, got {self.images_per_object_per_bin}")
        require(len(self.split_fractions) == 3 and all(f >= 0 for f in self.split_fractions)
                and abs(sum(self.split_fractions) - 1.0) < 1e-6,
                f"dataset.splits: train/val/test fractions must be >= 0 and sum to 1, got {self.split_fractions}")
        require(len(self.bins) >= 1, "bins: at least one phase-angle bin is needed")
        lo, hi = self.extent_px
        require(0 < lo <= hi, f"dataset.extent_px: need 0 < min <= max, got [{lo}, {hi}]")
        require(hi <= min(self.camera.width, self.camera.height),
                f"dataset.extent_px: max {hi} px does not fit the {self.camera.width}x{self.camera.height} frame")
        require(self.max_offset_px >= 0, "dataset.max_offset_px: must be >= 0")
        require(self.spp >= 1, f"render.spp: must be >= 1, got {self.spp}")
        require(self.batch_size >= 1, f"render.batch_size: must be >= 1, got {self.batch_size}")
        require(0 <= self.seed < 2**63, f"dataset.seed: must be in 0..2^63-1, got {self.seed}")
        require(self.images_per_object_per_bin <= MAX_IMAGES_PER_OBJECT_PER_BIN,
                f"dataset.images_per_object_per_bin: at most {MAX_IMAGES_PER_OBJECT_PER_BIN:,}, got "
                f"{self.images_per_object_per_bin:,}")
        samples = self.batch_size * self.spp * min(self.camera.width * self.camera.height, (math.ceil(hi) + 3) ** 2)
        require(samples < 2**32, f"render.spp: {self.spp} samples a pixel over render.batch_size={self.batch_size} views "
                f"of up to {hi:g} px is {samples:,} samples a pass, beyond Dr.Jit's 2^32; lower render.spp or "
                "render.batch_size")
        names = [s.name for s in self.sensors]
        require(len(set(names)) == len(names), f"sensors: duplicate sensor names {names}")
        require(not set(names) & {"clean", "mask", "parts"}, "sensors: 'clean', 'mask', 'parts' are reserved names")
        if self.tracks is not None:
            for b in self.bins:
                self.tracks.check_fits(b.operational_deg, self.extent_px, f"bin {b.index}")

    @property
    def path(self) -> Path:
        return Path(self.root) / self.name

    def split_counts(self) -> dict[str, int]:
        """Images (a track dataset: tracks) per object, bin and split: train and val rounded from the fractions,
        test the rest."""
        n = self.images_per_object_per_bin
        train = round(n * self.split_fractions[0])
        val = min(round(n * self.split_fractions[1]), n - train)
        return {"train": train, "val": val, "test": n - train - val}

    def lock(self) -> dict:
        """The fields that determine the dataset's bytes, as plain values (saved as ``config.yaml``)."""
        d = dataclasses.asdict(self)
        for key in ("name", "root", "batch_size"):  # where and how fast, not what
            d.pop(key)
        if d["tracks"] is None:  # a dataset of independent views locks what it always locked
            d.pop("tracks")
        d["objects"] = list(self.objects)
        d["bins"] = [{"index": b.index, "train_deg": list(b.train_deg), "operational_deg": list(b.operational_deg)}
                     for b in self.bins]
        return _plain(d)


def _plain(value):
    """Tuples to lists, recursively, so the lock compares equal to its YAML round trip."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value
