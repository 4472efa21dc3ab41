"""Rendered datasets as training data: one phase bin's images, labels and metadata.

Reads a dataset through :class:`prlearn.render.store.StoredDataset` (``manifest.csv`` plus one
folder of 16-bit PNGs per sensor setting). Every check happens when the images are opened,
before any training step: a missing or foreign folder, missing manifest columns, missing
files and unreadable images are one-line errors naming the path. Images are held in RAM as uint16
when they fit (``in_memory: auto``) and are read lazily from disk otherwise.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset

from prlearn.errors import PrlearnError, require
from prlearn.files import read_png
from prlearn.render.store import Manifest, StoredDataset, to_unit

#: Fraction of the currently available RAM that ``in_memory: auto`` may fill.
RAM_FRACTION = 0.5
#: Images a reading thread decodes per task: one task per image spends more time in the pool than decoding
#: (a 64 x 64 16-bit PNG takes about 0.12 ms), so a dataset is read in chunks (``scripts/bench_io.py``).
READ_CHUNK = 256


def available_ram_bytes() -> int:
    return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def _read_image(path: Path) -> np.ndarray | str:
    try:
        image = read_png(path)
    except PrlearnError as exc:
        return str(exc)
    return image if image.dtype == np.uint16 else f"{path}: not a 16-bit image"


#: The per-item metadata arrays of :class:`BinImages` (besides ``paths`` and ``images``).
_PER_ITEM = ("labels", "phase_deg", "extent_px", "objects", "sensors", "bins")


@dataclass
class BinImages(Dataset):
    """The images of one bin and split for some sensor settings; item i is (image [1, H, W] / 65535, label).

    ``images`` is a uint16 array [N, H, W] when held in RAM, else None and ``paths`` are read per item.
    """

    paths: list[Path]
    labels: np.ndarray
    phase_deg: np.ndarray
    extent_px: np.ndarray
    objects: np.ndarray
    sensors: np.ndarray
    bins: np.ndarray
    images: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.paths)

    def image(self, i: int) -> np.ndarray:
        if self.images is not None:
            return self.images[i]
        image = _read_image(self.paths[i])
        if isinstance(image, str):
            raise PrlearnError(image)
        return image

    def __getitem__(self, i: int) -> tuple[torch.Tensor, int]:
        return torch.from_numpy(to_unit(self.image(i)))[None], int(self.labels[i])

    def __getitems__(self, indices: list[int]) -> tuple[torch.Tensor, torch.Tensor]:
        """A whole batch in one read (the DataLoader's batched fetch; :func:`batch_loader` passes it through
        as is): images [B, 1, H, W] / 65535 and labels [B], the same values as item by item."""
        rows = np.asarray(indices, dtype=np.int64)
        return torch.from_numpy(self.unit_images(rows)), torch.from_numpy(self.labels[rows])

    def subset(self, rows: np.ndarray) -> BinImages:
        """The items at ``rows`` (indices), in that order."""
        return BinImages(paths=[self.paths[i] for i in rows], **{f: getattr(self, f)[rows] for f in _PER_ITEM},
                         images=None if self.images is None else self.images[rows])

    def concat(self, other: BinImages) -> BinImages:
        """These items followed by ``other``'s (held in RAM when both are, else read lazily)."""
        both = self.images is not None and other.images is not None
        return BinImages(paths=self.paths + other.paths,
                         **{f: np.concatenate([getattr(self, f), getattr(other, f)]) for f in _PER_ITEM},
                         images=np.concatenate([self.images, other.images]) if both else None)

    def tensors(self) -> tuple[torch.Tensor, torch.Tensor]:
        """All images [N, 1, H, W] float32 and labels [N] (for evaluation)."""
        return torch.from_numpy(self.unit_images()), torch.from_numpy(self.labels)

    def unit_images(self, rows: np.ndarray | None = None) -> np.ndarray:
        """Images [len(rows), 1, H, W] float32 (value / 65535) at these item indices (None: every item)."""
        if self.images is not None:
            stack = self.images if rows is None else self.images[rows]
        else:
            stack = np.stack([self.image(i) for i in (range(len(self)) if rows is None else rows)])
        return to_unit(stack)[:, None]


def load_bin(dataset: StoredDataset | Path, bin_index: int | None, split: str, sensors: tuple[str, ...],
             in_memory: str | bool = "auto", manifest: Manifest | None = None,
             classes: tuple[str, ...] | None = None) -> BinImages:
    """Images of ``split`` in ``bin_index`` (None: every bin), one item per (manifest row, sensor).

    ``manifest``: the rows to choose from (default: the dataset's whole manifest). Labels
    index ``classes`` (default: the dataset's own class names); objects outside ``classes``
    get label -1 (novel objects).
    """
    store = dataset if isinstance(dataset, StoredDataset) else StoredDataset.open(dataset)
    manifest = store.manifest if manifest is None else manifest
    index = {name: i for i, name in enumerate(store.manifest.class_names() if classes is None else classes)}
    chosen = manifest.where(split, bin_index)
    require(len(chosen), f"{store.path}: no {split} images in bin {bin_index}")
    for sensor in sensors:
        store.require_sensor(sensor)
    n = len(chosen)
    paths = [store.image_path(s, f) for s in sensors for f in chosen["file"]]
    missing = [p for p in paths if not p.is_file()]
    if missing:
        raise PrlearnError(f"{len(missing)} image file(s) listed in {store.path / 'manifest.csv'} are missing, first: "
                           f"{missing[0]}; re-run scripts/render.py on this dataset to restore them")
    tile = lambda column: np.tile(column, len(sensors))  # noqa: E731 (item order: sensor-major)
    meta = BinImages(
        paths=paths,
        labels=tile(np.array([index.get(str(o), -1) for o in chosen["object"]], dtype=np.int64)),
        phase_deg=tile(chosen["phase_deg"]),
        extent_px=tile(chosen["extent_px"]),
        objects=tile(chosen["object"]),
        sensors=np.repeat(np.array(sensors), n),
        bins=tile(chosen["bin"]),
    )
    if _fits_in_memory(meta, in_memory):
        meta.images = read_images(paths)
    else:
        read_images(paths, keep=False)  # a corrupt file fails here, by name, not halfway through an epoch
    return meta


def _fits_in_memory(meta: BinImages, in_memory: str | bool) -> bool:
    if in_memory in (True, False):
        return bool(in_memory)
    require(in_memory == "auto", f"data.in_memory: must be auto, true or false, got {in_memory!r}")
    first = _read_image(meta.paths[0])
    if isinstance(first, str):
        raise PrlearnError(first)
    return first.nbytes * len(meta) < RAM_FRACTION * available_ram_bytes()


def _checked_shape(path: Path) -> tuple[int, ...] | str:
    """The shape of a readable image (decoded and dropped), or the error message."""
    image = _read_image(path)
    return image if isinstance(image, str) else image.shape


def read_images(paths: list[Path], keep: bool = True) -> np.ndarray | None:
    """Every image as one uint16 array (or only checked, ``keep=False``); unreadable files are reported by name."""
    read = _read_image if keep else _checked_shape
    chunks = [paths[i:i + READ_CHUNK] for i in range(0, len(paths), READ_CHUNK)]
    with ThreadPoolExecutor(max_workers=4) as pool:  # decoding releases the GIL
        images = [image for chunk in pool.map(lambda part: [read(p) for p in part], chunks) for image in chunk]
    bad = [img for img in images if isinstance(img, str)]
    if bad:
        raise PrlearnError(f"{len(bad)} unreadable image(s), first: {bad[0]}; re-render them "
                           "(delete the files and re-run scripts/render.py on this dataset)")
    shapes = {img.shape if keep else img for img in images}
    require(len(shapes) == 1, f"images of different sizes {sorted(shapes)} in one dataset")
    return np.stack(images) if keep else None


@dataclass
class CropImages(Dataset):
    """Training images already normalised to the network's crops: item i is (crop [1, S, S] float32, label).

    Made once by :meth:`of` when nothing changes the images between epochs (no augmentation):
    the input normalisation is then the same every epoch. A 16 x 16 float32 crop takes an
    eighth of the bytes of a 64 x 64 uint16 image.
    """

    crops: torch.Tensor
    labels: np.ndarray

    @classmethod
    def of(cls, data: BinImages, normalize: Callable[[torch.Tensor], torch.Tensor],
           batch_size: int = 1024) -> CropImages:
        """The crops ``normalize`` makes of every image of ``data`` (in batches, without gradients)."""
        chunks = []
        with torch.no_grad():
            for start in range(0, len(data), batch_size):
                images, _ = data.__getitems__(range(start, min(start + batch_size, len(data))))
                chunks.append(normalize(images))
        return cls(torch.cat(chunks), data.labels)

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, i: int) -> tuple[torch.Tensor, int]:
        return self.crops[i], int(self.labels[i])

    def __getitems__(self, indices: list[int]) -> tuple[torch.Tensor, torch.Tensor]:
        rows = torch.as_tensor(np.asarray(indices, dtype=np.int64))
        return self.crops[rows], torch.from_numpy(self.labels[rows.numpy()])


class CropSource(L.LightningDataModule):
    """A data module of one bin that can serve training batches as the network's crops.

    ``RecognizerModule.setup`` sets :attr:`normalize` (a copy of the network's input
    normalisation) when the recipe has no augmentation; training steps then skip it.
    Subclasses say what they trained on: :attr:`val_images` (raw, for validation and
    calibration), :attr:`train_images_per_epoch` and :attr:`outlier_images`.
    """

    normalize: Callable[[torch.Tensor], torch.Tensor] | None = None
    _class_names: tuple[str, ...] = ()  # set by a subclass's setup

    @property
    def class_names(self) -> tuple[str, ...]:
        """Object names in label order (after :meth:`setup`): class i of the bin network is ``class_names[i]``."""
        return self._class_names

    @property
    def val_images(self) -> BinImages:
        raise NotImplementedError

    @property
    def train_images_per_epoch(self) -> int:
        raise NotImplementedError

    @property
    def outlier_images(self) -> int:
        raise NotImplementedError


class RecognitionDataModule(CropSource):
    """Training and validation images of one phase bin, all sensor settings mixed (crisp and blurry).

    ``outliers``: a dataset of objects outside the catalog (``catalog.path: outliers``)
    whose images of this bin join the training set with label -1 (outlier exposure).
    ``normalize``: the network's input normalisation, to serve training batches as crops made
    once (:class:`CropImages`; for a recipe without augmentation); validation batches are
    always raw images.
    """

    def __init__(self, dataset: str | Path, bin_index: int, sensors: tuple[str, ...] = ("crisp", "blurry"),
                 batch_size: int = 128, in_memory: str | bool = "auto", num_workers: int = 0, seed: int = 0,
                 outliers: str | Path | None = None, normalize: Callable[[torch.Tensor], torch.Tensor] | None = None):
        super().__init__()
        self.dataset, self.bin_index, self.sensors = Path(dataset), bin_index, tuple(sensors)
        self.batch_size, self.in_memory, self.num_workers, self.seed = batch_size, in_memory, num_workers, seed
        self.outlier_dataset = None if outliers is None else Path(outliers)
        self.splits: dict[str, BinImages] = {}
        self.outliers: BinImages | None = None
        self._train_crops: CropImages | None = None
        self._order = torch.Generator().manual_seed(seed)  # the training order: each epoch draws from it
        self.normalize = normalize

    @property
    def normalize(self) -> Callable[[torch.Tensor], torch.Tensor] | None:
        return self._normalize

    @normalize.setter
    def normalize(self, value: Callable[[torch.Tensor], torch.Tensor] | None) -> None:
        """A new normalisation drops the crops made with the old one (they are remade on next use)."""
        self._normalize, self._train_crops = value, None

    def setup(self, stage: str | None = None) -> None:
        if self.splits:
            return
        store = StoredDataset.open(self.dataset)
        self._class_names = classes = store.manifest.class_names()
        for split in ("train", "val"):  # test images are for prlearn.learn.evaluation, end to end
            self.splits[split] = load_bin(store, self.bin_index, split, self.sensors, self.in_memory)
        if self.outlier_dataset is not None:
            self.outliers = load_bin(self.outlier_dataset, self.bin_index, "train", self.sensors, self.in_memory,
                                     classes=classes)
            known = set(classes) & set(self.outliers.objects)
            require(not known, f"{self.outlier_dataset}: outlier dataset holds catalog object(s) {sorted(known)}")

    def _loader(self, data: BinImages | CropImages, shuffle: bool) -> DataLoader:
        return batch_loader(data, self.batch_size, shuffle, self._order if shuffle else self.seed, self.num_workers)

    def train_set(self) -> BinImages | CropImages:
        """The training images (and outliers), as crops when ``normalize`` is given (made on first use)."""
        train = self.splits["train"]
        train = train if self.outliers is None else train.concat(self.outliers)
        if self.normalize is None:
            return train
        if self._train_crops is None:
            self._train_crops = CropImages.of(train, self.normalize)
        return self._train_crops

    def train_dataloader(self) -> DataLoader:
        return self._loader(self.train_set(), shuffle=True)

    def val_dataloader(self) -> DataLoader:
        return self._loader(self.splits["val"], shuffle=False)

    @property
    def val_images(self) -> BinImages:
        return self.splits["val"]

    @property
    def train_images_per_epoch(self) -> int:
        return len(self.splits["train"])

    @property
    def outlier_images(self) -> int:
        return 0 if self.outliers is None else len(self.outliers)

    def state_dict(self) -> dict:
        """The training order's generator, as a checkpoint saves it: a resumed fit shuffles its next epoch
        as the uninterrupted fit would have."""
        return {"order": self._order.get_state()}

    def load_state_dict(self, state: dict) -> None:
        if "order" in state:
            self._order.set_state(state["order"])



def batch_loader(data: BinImages | CropImages, batch_size: int, shuffle: bool, seed: int | torch.Generator = 0,
                 num_workers: int = 0) -> DataLoader:
    """Batches (images [B, 1, H, W], labels [B]) of ``data``, each read in one piece (``__getitems__``);
    shuffled by ``seed`` (a Generator, or a new one seeded with it), the last partial batch dropped when shuffling."""
    generator = seed if isinstance(seed, torch.Generator) else torch.Generator().manual_seed(seed)
    return DataLoader(data, batch_size=batch_size, shuffle=shuffle, generator=generator,
                      num_workers=num_workers, persistent_workers=num_workers > 0, collate_fn=_as_is,
                      drop_last=shuffle and len(data) > batch_size)


def _as_is(batch: tuple[torch.Tensor, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
    """The collate step of :func:`batch_loader`: ``__getitems__`` already returns a whole batch."""
    return batch
