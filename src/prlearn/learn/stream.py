"""Training views rendered while training runs: no PNG is written, and every batch holds views never seen before.

A stream batch is a pure function of (run seed, bin, global batch index g): for each catalog
object o (in label order) and each j < ``views_per_object``, view (g, o, j) has the seed
``SeedSequence([STREAM_TAG, seed, bin, g, crc32(o), j])`` (a different entropy than any
stored image's, ``prlearn.render.dataset.image_seed``); its geometry is drawn from the bin's
training phase range exactly as a stored training view's (``prlearn.render.views``), it is
rendered by the batched renderer at ``spp`` samples per pixel, and each of its
``sensor_draws`` images gets its own sensor drawn from ``sensors`` (:class:`SensorRanges`)
with the Generator ``default_rng([view seed, SENSOR_STREAM])``, which also draws the noise
(:meth:`prlearn.render.sensor.SensorRanges.images`). With ``sensor_source: stored`` the view
is instead seen through each of the dataset's own sensor settings (crisp and blurry), one
image each, as a stored view is, its noise from ``default_rng([view seed, SENSOR_STREAM,
crc32(sensor name)])``. With ``sensor_source: mixed`` view j of a batch is seen through the
dataset's setting j mod S (S settings: crisp and blurry in turn), noise seeded as with
``stored``, and its other ``sensor_draws`` - 1 images through sensors drawn from the ranges, as
with ``ranges``: the training set holds the test sensors and a spread around them.

Shapes: with ``shape_variants`` = K > 1, view (g, o, j) shows shape variant (g * views_per_object
+ j) mod K of object o (``prlearn.catalog.variants``: variant 0 is the catalog's mesh, the
others stretched and smoothly warped, their booms and antennas optionally widened or left out,
by seeded draws that stay nearest their own object in shape), so every batch holds each
object's variants in turn and the class is a family of shapes rather than one mesh.

A view with no lit surface (a radiance peak of 0: boxy spacecraft at high phase) is
resampled with the seed of attempt k = 1, 2, ... (``SeedSequence([..., j, k])``) until it
sees one, so no class holds pure-noise images.

Rendering: the views of ``batches_per_block`` consecutive batches of a rank are rendered per
object in one pass (the batched renderer's cost is per pass, and an image does not depend on
the views that share its pass), then yielded batch by batch.

Sharding: with R ranks and W DataLoader workers, rank r takes the batches g = e * B + i
(epoch e, i < B = ``batches_per_epoch``) with i = r (mod R); its list is cut into blocks of
``batches_per_block``, and worker w renders the blocks m = w (mod W). No view is drawn twice;
the batches a rank sees in an epoch do not depend on W, their order does (the DataLoader
takes one batch from each worker in turn). The stream's position is the epoch: a resumed run
(Lightning resumes at an epoch boundary) continues with the next epoch's batches, bit for bit.

A pool (``pool_batches`` = N > 0, :class:`ViewPool`) renders a rank's share of the stream's
first N batches once, keeps their images (crops, with the default recipe) in RAM, and trains
every epoch on batches of them: the pool's images in the order of pass k's permutation
(``default_rng([STREAM_TAG, seed, bin, rank, k, POOL_WORD])``), pass after pass, so every
image is seen once before any is seen twice. A stream epoch costs render + sensor + crop +
step; a pool epoch costs the step alone, at the price of a finite set of views.
"""

from __future__ import annotations

import logging
import time
import zlib
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from lightning.pytorch.utilities.exceptions import SIGTERMException
from torch.utils.data import DataLoader, IterableDataset, get_worker_info

from prlearn.catalog import load_catalog, select_objects
from prlearn.catalog.variants import class_variants
from prlearn.errors import require
from prlearn.learn.data import BinImages, CropSource, batch_loader, load_bin
from prlearn.render.sensor import SENSOR_STREAM, SensorModel, SensorRanges, sensor_rng
from prlearn.render.spec import DatasetSpec
from prlearn.render.store import StoredDataset, to_unit
from prlearn.schema import plain

log = logging.getLogger(__name__)

#: First entropy word of every stream seed: keeps stream seeds apart from stored image seeds.
STREAM_TAG = 0x5743_5452  # "STRW"
#: Last entropy word of the Generator that picks a batch's outlier images.
OUTLIER_WORD = 0x4F55_544C  # "OUTL"
#: Last entropy word of the Generator that orders a pool's images in one pass.
POOL_WORD = 0x504F_4F4C  # "POOL"
#: Where a streamed image's sensor comes from (:attr:`StreamSettings.sensor_source`).
SENSOR_SOURCES = ("ranges", "stored", "mixed")


@dataclass(frozen=True)
class StreamSettings:
    """How training views are streamed (the ``stream`` group): batch = objects x views_per_object x sensor_draws."""

    views_per_object: int = 2
    sensor_draws: int = 2
    batches_per_epoch: int = 480
    batches_per_block: int = 32
    spp: int = 4
    outliers_per_batch: int = 4    # stored outlier images added to each batch (label -1) when the recipe uses them
    pool_batches: int = 0          # 0: fresh views in every batch; N: the stream's first N batches, rendered once
    shape_variants: int = 1        # meshes per object (prlearn.catalog.variants; 1: the catalog's mesh alone)
    shape_stretch: float = 0.15    # a variant's stretch along each principal axis: up to +-this fraction
    shape_warp: float = 0.04       # a variant's smooth displacement, RMS as a fraction of the bounding radius
    shape_appendage_width: float = 1.0   # a variant's booms and antennas widened by up to this factor (1: as built)
    shape_appendage_stowed: float = 0.0  # the probability that a variant leaves out each long boom or antenna
    sensor_source: str = "ranges"  # ranges: drawn from `sensors`; stored: the dataset's settings; mixed: one of each
    sensors: SensorRanges = field(default_factory=SensorRanges)

    def __post_init__(self) -> None:
        require(self.sensor_source in SENSOR_SOURCES,
                f"stream.sensor_source: must be one of {SENSOR_SOURCES}, got {self.sensor_source!r}")
        for name in ("views_per_object", "sensor_draws", "batches_per_epoch", "batches_per_block", "spp",
                     "shape_variants"):
            require(getattr(self, name) >= 1, f"stream.{name}: must be >= 1, got {getattr(self, name)}")
        for name in ("outliers_per_batch", "pool_batches"):
            require(getattr(self, name) >= 0, f"stream.{name}: must be >= 0, got {getattr(self, name)}")
        require(0.0 <= self.shape_stretch < 0.5, f"stream.shape_stretch: must be in [0, 0.5), got {self.shape_stretch}")
        require(0.0 <= self.shape_warp <= 0.2, f"stream.shape_warp: must be in [0, 0.2], got {self.shape_warp}")
        require(1.0 <= self.shape_appendage_width <= 10.0,
                f"stream.shape_appendage_width: must be in [1, 10], got {self.shape_appendage_width}")
        require(0.0 <= self.shape_appendage_stowed < 1.0,
                f"stream.shape_appendage_stowed: must be in [0, 1), got {self.shape_appendage_stowed}")


def view_seed(seed: int, bin_index: int, batch: int, object_name: str, j: int, attempt: int = 0) -> int:
    """The 64-bit seed of streamed view (batch, object, j), at resampling attempt ``attempt``."""
    entropy = [STREAM_TAG, seed, bin_index, batch, zlib.crc32(object_name.encode()), j]
    return int(np.random.SeedSequence(entropy + ([attempt] if attempt else [])).generate_state(1, np.uint64)[0])


def rank_batches(epoch: int, batches_per_epoch: int, rank: int = 0, world: int = 1) -> range:
    """The global indices of the batches rank ``rank`` of ``world`` draws in one epoch, in order."""
    return range(epoch * batches_per_epoch + rank, (epoch + 1) * batches_per_epoch, world)


def worker_blocks(batches: range, per_block: int, worker: int = 0, workers: int = 1) -> list[range]:
    """The blocks of ``per_block`` consecutive batches of ``batches`` that worker ``worker`` of ``workers`` renders."""
    blocks = [batches[k:k + per_block] for k in range(0, len(batches), per_block)]
    return blocks[worker::workers]


class StreamedViews(IterableDataset):
    """One epoch of streamed training batches (images [B, 1, H, W], labels [B]) of one bin per iteration.

    ``dataset``: the run's dataset spec (camera, bins, extents, offsets, catalog, variant);
    its ``spp`` is replaced by the stream's. ``normalize``: when given (the network's input
    normalisation), batches hold its crops instead of raw images. ``world`` / ``rank``: the
    data-parallel layout (from Lightning under DDP). ``outliers``: images of objects outside
    the catalog, as the batches hold them (crops or raw); batch g appends
    ``outliers_per_batch`` of them with label -1, chosen by ``default_rng([STREAM_TAG, seed,
    bin, g, OUTLIER_WORD])``. Set :attr:`epoch` before iterating.
    """

    def __init__(self, dataset: DatasetSpec, bin_index: int, settings: StreamSettings, seed: int = 0,
                 normalize: Callable[[torch.Tensor], torch.Tensor] | None = None, rank: int = 0, world: int = 1,
                 outliers: torch.Tensor | None = None):
        super().__init__()
        require(bin_index < len(dataset.bins), f"bin: {bin_index} is not a bin of dataset {dataset.name}")
        require(settings.sensor_source != "mixed" or settings.sensor_draws >= 2,
                f"stream.sensor_draws: {settings.sensor_draws}, but stream.sensor_source=mixed sees each view through "
                "one of the dataset's sensor settings and at least one drawn sensor; set stream.sensor_draws >= 2")
        require(settings.sensor_source != "stored" or settings.sensor_draws == len(dataset.sensors),
                f"stream.sensor_draws: {settings.sensor_draws}, but stream.sensor_source=stored sees each view through "
                f"the dataset's {len(dataset.sensors)} sensor settings; set stream.sensor_draws={len(dataset.sensors)}")
        self.dataset, self.bin_index, self.settings, self.seed = dataset, bin_index, settings, seed
        self.normalize, self.rank, self.world, self.outliers = normalize, rank, world, outliers
        self.epoch = 0
        self._renderers = self.objects = self.shapes = None  # built in the process that iterates (a worker has its own)
        self.resampled = 0  # views with no lit surface replaced, in this process

    def __getstate__(self) -> dict:
        """What a DataLoader worker receives: the settings, not the scenes (each process builds its own)."""
        return {**self.__dict__, "_renderers": None, "objects": None, "shapes": None}

    def __len__(self) -> int:
        """Batches per epoch of this rank (all its workers together)."""
        return len(rank_batches(0, self.settings.batches_per_epoch, self.rank, self.world))

    def _setup(self) -> None:
        from prlearn.render.dataset import make_renderer
        from prlearn.render.variant import use_variant

        variant = use_variant(self.dataset.variant)
        catalog = select_objects(load_catalog(self.dataset.catalog_path), list(self.dataset.objects))
        self.objects = sorted(catalog, key=lambda o: o.label)
        self.labels = {o.name: i for i, o in enumerate(self.objects)}  # class i = i-th object in label order
        st = self.settings
        self.shapes = class_variants(self.objects, st.shape_variants, st.shape_stretch, st.shape_warp, self.seed,
                                     st.shape_appendage_width, st.shape_appendage_stowed)
        self._renderers = {name: [make_renderer(v, self.dataset.camera, st.spp, variant) for v in shapes]
                           for name, shapes in self.shapes.items()}

    def __iter__(self) -> Iterator[tuple[torch.Tensor, torch.Tensor]]:
        info = get_worker_info()
        worker, workers = (info.id, info.num_workers) if info is not None else (0, 1)
        if info is not None:
            torch.set_num_threads(1)  # the workers share the cores with the training step
        batches = rank_batches(self.epoch, self.settings.batches_per_epoch, self.rank, self.world)
        for block in worker_blocks(batches, self.settings.batches_per_block, worker, workers):
            yield from self.block(block)

    def batch(self, g: int) -> tuple[torch.Tensor, torch.Tensor]:
        """Global batch ``g`` alone (the same tensors as inside any block)."""
        return self.block(range(g, g + 1))[0]

    def block(self, batches: range) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """The batches ``batches``: images (crops when ``normalize`` is set) [B, 1, S, S] and labels [B], objects
        in label order within each batch, each with its outliers."""
        images, labels = self.views_block(batches)
        return [self.with_outliers(g, images[k], labels[k]) for k, g in enumerate(batches)]

    def views_block(self, batches: range) -> tuple[torch.Tensor, torch.Tensor]:
        """The catalog views of ``batches``, without outliers: images [len(batches), B, 1, S, S] (crops when
        ``normalize`` is set) and labels [len(batches), B]; each object's views rendered in one pass."""
        if self._renderers is None:
            self._setup()
        n, draws = self.settings.views_per_object, self.settings.sensor_draws
        pending, labels = [], []
        # One object's sensor images are made in a second thread while the next object renders: NumPy, SciPy
        # and Dr.Jit's kernel release the GIL, and an image depends on its own view alone.
        with ThreadPoolExecutor(max_workers=1) as sensor_thread:
            for obj in self.objects:  # [len(batches) * n * draws] images each, batch-major
                pending.append(sensor_thread.submit(self.sensor_images, *self._lit_views(obj, batches)))
                labels.append(np.full((len(batches), n * draws), self.labels[obj.name], dtype=np.int64))
            images = [p.result() for p in pending]
        images = np.concatenate([x.reshape(len(batches), n * draws, *x.shape[1:]) for x in images], axis=1)
        flat = torch.from_numpy(to_unit(images)).reshape(-1, 1, *images.shape[2:])  # [batches * B, 1, H, W]
        if self.normalize is not None:
            with torch.no_grad():
                flat = self.normalize(flat)
        return flat.reshape(len(batches), -1, *flat.shape[1:]), torch.from_numpy(np.concatenate(labels, axis=1))

    def sensor_images(self, radiance: np.ndarray, seeds: np.ndarray) -> np.ndarray:
        """``sensor_draws`` sensor images (uint16 DN) per clean radiance image [V, H, W] (batch-major, as
        ``_lit_views`` returns them), at rows i * draws + d: drawn sensors, the dataset's own settings in their
        order, or one of those followed by drawn ones (``sensor_source``; module docstring)."""
        source, draws = self.settings.sensor_source, self.settings.sensor_draws
        if source == "ranges":
            return self.settings.sensors.images(radiance, seeds, draws)[0]
        if source == "stored":
            per_sensor = [self._stored_images(sensor, radiance, seeds) for sensor in self.dataset.sensors]
            return np.stack(per_sensor, axis=1).reshape(-1, *radiance.shape[1:])
        sensors = self.dataset.sensors
        which = (np.arange(len(seeds)) % self.settings.views_per_object) % len(sensors)  # view j: setting j mod S
        stored = np.empty(radiance.shape, dtype=np.uint16)
        for k, sensor in enumerate(sensors):
            rows = np.flatnonzero(which == k)
            if len(rows):
                stored[rows] = self._stored_images(sensor, radiance[rows], seeds[rows])
        drawn = self.settings.sensors.images(radiance, seeds, draws - 1)[0].reshape(len(seeds), draws - 1,
                                                                                     *radiance.shape[1:])
        return np.concatenate([stored[:, None], drawn], axis=1).reshape(-1, *radiance.shape[1:])

    @staticmethod
    def _stored_images(sensor: SensorModel, radiance: np.ndarray, seeds: np.ndarray) -> np.ndarray:
        """``sensor`` (a stored setting) applied to each view, its noise from ``[view seed, SENSOR_STREAM,
        crc32(sensor name)]``."""
        return sensor.apply(radiance, [sensor_rng(s, sensor.name, SENSOR_STREAM) for s in seeds])

    def with_outliers(self, g: int, images: torch.Tensor, labels: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Batch ``g``'s images and labels with its ``outliers_per_batch`` outlier images (label -1) appended."""
        count = self.settings.outliers_per_batch
        if self.outliers is None or not count:
            return images, labels
        rng = np.random.default_rng([STREAM_TAG, self.seed, self.bin_index, g, OUTLIER_WORD])
        chosen = torch.from_numpy(rng.choice(len(self.outliers), size=count, replace=len(self.outliers) < count))
        return torch.cat([images, self.outliers[chosen]]), torch.cat([labels, torch.full((count,), -1)])

    def _lit_views(self, obj, batches: range) -> tuple[np.ndarray, np.ndarray]:
        """Radiance [V, H, W] and seeds [V] of the object's views in ``batches`` (batch-major), each lit."""
        from prlearn.render.dataset import render_lit
        from prlearn.render.views import ViewSampling

        spec, b = self.dataset, self.dataset.bins[self.bin_index]
        sampling = ViewSampling(b.range_for_split("train"), spec.extent_px, spec.max_offset_px)
        n = self.settings.views_per_object
        keys = [(g, j) for g in batches for j in range(n)]
        seeds, rendered, redrawn = render_lit(
            len(keys), lambda i, attempt: view_seed(self.seed, self.bin_index, keys[i][0], obj.name, keys[i][1], attempt),
            lambda rows, seeds: self._render(obj.name, [self.shape_of(*keys[i]) for i in rows], seeds, sampling),
            lambda i: f"{obj.name}: streamed view {keys[i]} of bin {self.bin_index}")
        self.resampled += redrawn
        return rendered.radiance, np.array(seeds, dtype=np.uint64)

    def shape_of(self, batch: int, j: int) -> int:
        """The shape variant of view (batch, object, j): every variant in turn, the same for every object."""
        return (batch * self.settings.views_per_object + j) % self.settings.shape_variants

    def _render(self, name: str, shapes: list[int], seeds: list[int], sampling):
        """Views from ``seeds`` of object ``name``, view i of its shape variant ``shapes[i]``, in that order
        (``RenderedViews``)."""
        from prlearn.render.raycast import RenderedViews
        from prlearn.render.views import sample_views

        shapes, out = np.asarray(shapes), None
        for k in np.unique(shapes):
            rows = np.flatnonzero(shapes == k)
            views = sample_views([int(seeds[i]) for i in rows], [sampling] * len(rows), self.dataset.camera,
                                 self.shapes[name][k].bounding_radius_m)
            part = self._renderers[name][k](views)
            if out is None:
                out = RenderedViews(np.empty((len(seeds), *part.radiance.shape[1:]), part.radiance.dtype),
                                    np.empty((len(seeds), *part.coverage.shape[1:]), part.coverage.dtype))
            out.radiance[rows], out.coverage[rows] = part.radiance, part.coverage
        return out


class ViewPool(IterableDataset):
    """A rank's share of the stream's first ``pool_batches`` batches, rendered once and held in RAM; one epoch of
    training batches (images [B, 1, S, S], labels [B]) per iteration, as the stream's batches are.

    Epoch e holds this rank's ``len(rank_batches(e, ...))`` batches of ``stream``'s batch size,
    taken in turn from the pool's images in the order of pass 0's permutation, then pass 1's,
    and so on (module docstring); batch i of epoch e gets the outliers of the stream's global
    batch ``rank_batches(e, ...)[i]``. ``log_every``: a progress line after that share of
    the pool is rendered. ``interrupted``: asked before each block; when it holds, rendering stops with
    Lightning's ``SIGTERMException``, as a fit stops at its next step (the pool takes minutes to render, and a
    terminated run should not finish it first). Set :attr:`epoch` before iterating.
    """

    def __init__(self, stream: StreamedViews, log_every: float = 0.25, interrupted: Callable[[], bool] = lambda: False):
        super().__init__()
        s = stream.settings
        self.stream, self.log_every, self.epoch, self.interrupted = stream, log_every, 0, interrupted
        self.batches = rank_batches(0, s.pool_batches, stream.rank, stream.world)
        require(len(self.batches) > 0, f"stream.pool_batches: {s.pool_batches} leaves rank {stream.rank} of "
                f"{stream.world} no batch; use at least {stream.world}")
        self.images = self.labels = None

    def __len__(self) -> int:
        return len(self.stream)

    def build(self) -> None:
        """Render the pool (once; the scenes are built on first use) into tensors allocated once, after the first
        block gives the batch's size: the pool's memory is the pool itself, not its blocks and then their copy."""
        if self.images is not None:
            return
        per_block, filled = self.stream.settings.batches_per_block, 0
        blocks = [self.batches[k:k + per_block] for k in range(0, len(self.batches), per_block)]
        step = max(1, round(len(blocks) * self.log_every))
        start = time.perf_counter()
        for k, block in enumerate(blocks, 1):
            if self.interrupted():
                raise SIGTERMException(f"bin {self.stream.bin_index}: terminated while its view pool was rendered "
                                       f"({(k - 1) * per_block} of {len(self.batches)} batches)")
            x, y = self.stream.views_block(block)
            x, y = x.reshape(-1, *x.shape[2:]), y.reshape(-1)
            if k == 1:
                total = len(self.batches) * (len(y) // len(block))
                images, labels = x.new_empty((total, *x.shape[1:])), y.new_empty(total)
            images[filled:filled + len(y)], labels[filled:filled + len(y)] = x, y
            filled += len(y)
            if k % step == 0 or k == len(blocks):
                log.info("bin %d: view pool %d of %d batches rendered (%.0f s)", self.stream.bin_index,
                         min(k * per_block, len(self.batches)), len(self.batches), time.perf_counter() - start)
        self.images, self.labels = images, labels

    def order(self, positions: range) -> np.ndarray:
        """Pool indices of the images at ``positions`` of the sequence pass 0, pass 1, ... (one permutation each)."""
        n, s = len(self.labels), self.stream
        passes = range(positions.start // n, (positions.stop - 1) // n + 1)
        joined = np.concatenate([np.random.default_rng([STREAM_TAG, s.seed, s.bin_index, s.rank, k, POOL_WORD])
                                 .permutation(n) for k in passes])
        offset = passes.start * n
        return joined[positions.start - offset:positions.stop - offset]

    def __iter__(self) -> Iterator[tuple[torch.Tensor, torch.Tensor]]:
        self.build()
        s = self.stream
        size = len(self.labels) // len(self.batches)  # the stream's batch size
        batches = rank_batches(self.epoch, s.settings.batches_per_epoch, s.rank, s.world)
        first = self.epoch * len(batches) * size
        rows = torch.from_numpy(self.order(range(first, first + len(batches) * size)))
        for i, g in enumerate(batches):
            chosen = rows[i * size:(i + 1) * size]
            yield s.with_outliers(g, self.images[chosen], self.labels[chosen])


class StreamDataModule(CropSource):
    """Streamed training batches (:class:`StreamedViews`) and the stored validation images of one bin.

    ``stored``: the run's rendered dataset, for validation (its ``val`` split, ``sensors``)
    and class names; its training split is not read. ``outliers``: a stored outlier dataset
    (``catalog.path: outliers``) whose images of this bin join the batches. The stream's
    epoch is the trainer's (``reload_dataloaders_every_n_epochs=1`` rebuilds the loader each
    epoch), so a resumed fit continues the stream (a pool is rendered again, the same, and
    continues at the epoch's pass position); the checkpoint also keeps the stream's settings,
    and resuming with others is refused. A pool is rendered and iterated in this process
    (``num_workers`` applies to a stream without pool).
    """

    def __init__(self, spec: DatasetSpec, stored: Path, bin_index: int, settings: StreamSettings,
                 sensors: tuple[str, ...], batch_size: int = 512, num_workers: int = 0, seed: int = 0,
                 outliers: Path | None = None):
        super().__init__()
        self.spec, self.stored, self.bin_index, self.settings = spec, Path(stored), bin_index, settings
        self.sensors, self.batch_size, self.num_workers, self.seed = tuple(sensors), batch_size, num_workers, seed
        self.outlier_dataset = None if outliers is None else Path(outliers)
        self._val: BinImages | None = None
        self._outliers: BinImages | None = None
        self._stream: StreamedViews | ViewPool | None = None
        self._stream_key: tuple | None = None

    def setup(self, stage: str | None = None) -> None:
        if self._val is not None:
            return
        store = StoredDataset.open(self.stored)
        names = store.manifest.class_names()
        catalog = tuple(o.name for o in sorted(
            select_objects(load_catalog(self.spec.catalog_path), list(self.spec.objects)), key=lambda o: o.label))
        require(names == catalog, f"{self.stored}: its objects {list(names)} are not the streamed catalog's {list(catalog)}")
        self._val, self._class_names = load_bin(store, self.bin_index, "val", self.sensors), names
        if self.outlier_dataset is not None:
            self._outliers = load_bin(self.outlier_dataset, self.bin_index, "train", self.sensors, classes=names)

    def views(self, epoch: int) -> StreamedViews | ViewPool:
        """The training batches of one epoch, as this rank draws them: the stream, or its pool when
        ``pool_batches`` is set (one object across epochs, so scenes and pool are built once)."""
        trainer = getattr(self, "trainer", None)
        rank, world = (trainer.global_rank, trainer.world_size) if trainer is not None else (0, 1)
        key = (id(self.normalize), rank, world)
        if self._stream is None or self._stream_key != key:
            stream = StreamedViews(self.spec, self.bin_index, self.settings, self.seed, self.normalize, rank,
                                   world, self._outlier_batch_images())
            terminated = lambda: bool(getattr(trainer, "received_sigterm", False))  # noqa: E731 (Lightning's SIGTERM flag)
            self._stream = ViewPool(stream, interrupted=terminated) if self.settings.pool_batches else stream
            self._stream_key = key
        self._stream.epoch = epoch
        return self._stream

    def _outlier_batch_images(self) -> torch.Tensor | None:
        if self._outliers is None:
            return None
        images, _ = self._outliers.tensors()
        if self.normalize is None:
            return images
        with torch.no_grad():
            return torch.cat([self.normalize(images[k:k + 1024]) for k in range(0, len(images), 1024)])

    def train_dataloader(self) -> DataLoader:
        trainer = getattr(self, "trainer", None)
        epoch = trainer.current_epoch if trainer is not None else 0
        workers = 0 if self.settings.pool_batches else self.num_workers  # a pool lives in this process's RAM
        return DataLoader(self.views(epoch), batch_size=None, num_workers=workers,
                          multiprocessing_context="spawn" if workers else None)  # Dr.Jit's threads do not survive fork

    def val_dataloader(self) -> DataLoader:
        return batch_loader(self._val, self.batch_size, shuffle=False)

    @property
    def val_images(self) -> BinImages:
        return self._val

    @property
    def train_images_per_epoch(self) -> int:
        s = self.settings
        return s.batches_per_epoch * len(self._class_names) * s.views_per_object * s.sensor_draws

    @property
    def outlier_images(self) -> int:
        return 0 if self._outliers is None else self.settings.batches_per_epoch * self.settings.outliers_per_batch

    def state_dict(self) -> dict:
        return {"stream": plain(self.settings), "seed": self.seed}

    def load_state_dict(self, state: dict) -> None:
        """Refuse a checkpoint trained on another stream; a setting it predates counts at its default."""
        mine = self.state_dict()
        state = {**state, "stream": {**plain(StreamSettings()), **state.get("stream", {})}}
        require(state == mine, f"stream: the checkpoint was trained on the stream {state}, this run asks for {mine}; "
                "resume with the run's own stream settings")
