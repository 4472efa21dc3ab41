"""Writing a dataset under ``<root>/<name>/``: planned, sharded, resumable, streamed to disk.

Layout (see ``docs/datasets.md``)::

    config.yaml            the lock: everything that determines the bytes (resolved variant and
                           each object's mesh fingerprint included)
    manifest.csv           one row per image (columns: MANIFEST_COLUMNS; a track dataset adds TRACK_COLUMNS)
    clean/<file>           16-bit noise-free render, scaled so its brightest pixel is 65535
    mask/<file>            8-bit coverage (fraction of pixel samples that hit the object) x 255
    <sensor>/<file>        16-bit sensor image for each sensor setting (crisp, blurry, ...)
    parts/chunk_NNNNNN.csv the manifest rows of each finished chunk (what resuming skips)
    contact_sheet.png      objects x bins

Seeds: image (object, bin, split, index) has the 64-bit seed
SeedSequence([dataset seed, crc32(object), bin, split id, index]); it alone sets the
view geometry, the render's sample pattern and (with the sensor's name) the sensor noise,
so any image can be regenerated alone. Work is cut into chunks of ``batch_size`` images of
one object; shard k of n renders the chunks whose id is k mod n. The chunk size is the
lock's ``chunk_size`` (the ``batch_size`` of the job that started the dataset), so a job
resumed with another ``batch_size`` cuts the work as the files on disk were cut. A resumed job
checks that every file a finished chunk's part lists is on disk and renders the chunk again
if one is missing. Temporary files carry their shard's tag, so a shard's start-up clean-up
leaves other shards' writes alone; parts, lock and manifest are written durably (``fsync``).
"""

from __future__ import annotations

import logging
import os
import shutil
import time
import zlib
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from tqdm import tqdm

from prlearn.catalog import CatalogObject, load_catalog, select_objects
from prlearn.errors import PrlearnError, first_line, require
from prlearn.files import (
    atomic_write_text,
    atomic_writer,
    job_lock,
    read_csv,
    remove_stale_temporaries,
    write_csv,
    write_png,
)
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import projected_sun_direction
from prlearn.geometry.rotations import matrix_to_quat
from prlearn.render.materials import bsdf_dict
from prlearn.render.raycast import RenderedViews, render_views_batched
from prlearn.render.reference import ReferenceRenderer
from prlearn.render.scene import object_scene
from prlearn.render.sensor import sensor_rng
from prlearn.render.spec import SPLITS, DatasetSpec
from prlearn.render.store import StoredDataset, image_file
from prlearn.render.tracks import TRACK_COLUMNS, Track, draw_track
from prlearn.render.variant import is_vectorized, use_variant
from prlearn.render.views import ViewBatch, ViewSampling, sample_views

log = logging.getLogger(__name__)

MANIFEST_COLUMNS = [
    "file", "object", "label", "kind", "bin", "split", "index", "phase_deg", "range_m", "extent_px",
    "center_u", "center_v", "coi_u", "coi_v", "sun_u", "sun_v", "sun_x", "sun_y", "sun_z",
    "pos_x", "pos_y", "pos_z", "q_w", "q_x", "q_y", "q_z", "seed", "radiance_peak", "bounding_radius_m",
]


#: The lock's ``views`` entry: every view sees a lit surface (``render_lit``).
LIT_VIEWS = "lit"
#: Redraws of a view that sees no lit surface before the job gives up with an error.
MAX_ATTEMPTS = 64


def image_seed(dataset_seed: int, object_name: str, bin_index: int, split: str, index: int, attempt: int = 0) -> int:
    """The 64-bit seed of one image (see the module docstring); ``attempt`` k > 0 is its k-th redraw."""
    entropy = [dataset_seed, zlib.crc32(object_name.encode()), bin_index, SPLITS.index(split), index]
    return int(np.random.SeedSequence(entropy + ([attempt] if attempt else [])).generate_state(1, np.uint64)[0])


def render_lit(n: int, seed_of: Callable[[int, int], int], render: Callable[[list[int], list[int]], RenderedViews],
               describe: Callable[[int], str], frames: int = 1) -> tuple[list[int], RenderedViews, int]:
    """Render units 0..n-1 of ``frames`` views each (a view, or a track), every view seeing a lit surface;
    returns the units' final seeds, the renders (unit-major) and the redraw count.

    Unit i is drawn from ``seed_of(i, 0)``; a unit with a view that sees no lit surface
    (radiance peak 0: a boxy spacecraft at high phase, its sunlit faces turned away) is drawn
    again, whole, from ``seed_of(i, 1)``, ``seed_of(i, 2)``, ... ``render(indices, seeds)``
    renders the units at ``indices`` from those seeds; an image does not depend on the views
    that share its pass, so a redrawn unit's render is the one its final seed gives alone.
    ``describe(i)`` names unit i in the error raised after ``MAX_ATTEMPTS`` dark draws.
    """
    seeds = [seed_of(i, 0) for i in range(n)]
    rendered = render(list(range(n)), seeds)
    redrawn = 0
    for attempt in range(1, MAX_ATTEMPTS + 1):
        dark = np.flatnonzero(rendered.radiance.reshape(n, frames, -1).max(axis=2).min(axis=1) <= 0)
        if not dark.size:
            return seeds, rendered, redrawn
        redrawn += dark.size
        for i in dark:
            seeds[i] = seed_of(int(i), attempt)
        again = render(dark.tolist(), [seeds[i] for i in dark])
        rows = (dark[:, None] * frames + np.arange(frames)).ravel()
        rendered.radiance[rows], rendered.coverage[rows] = again.radiance, again.coverage
    raise PrlearnError(f"{describe(int(dark[0]))} sees no lit surface in {MAX_ATTEMPTS} draws; "
                       "is its whole phase range behind the object?")


def plan(spec: DatasetSpec, catalog: list[CatalogObject],
         chunk_size: int | None = None) -> list[list[tuple[CatalogObject, int, str, int]]]:
    """All images as chunks of (object, bin, split, index), at most ``chunk_size`` (default ``batch_size``)
    per chunk, one object each; a track dataset's chunks hold whole tracks (index = track x frames + frame)."""
    size = chunk_size or spec.batch_size
    frames = spec.tracks.frames if spec.tracks else 1
    size = max(frames, size - size % frames)
    counts = spec.split_counts()
    chunks = []
    for obj in catalog:
        items = [(obj, b.index, split, i) for b in spec.bins for split in SPLITS for i in range(counts[split] * frames)]
        chunks += [items[k:k + size] for k in range(0, len(items), size)]
    return chunks


def manifest_columns(spec: DatasetSpec) -> list[str]:
    """The manifest's columns: the view columns, and a track dataset's track columns after them."""
    return MANIFEST_COLUMNS + (TRACK_COLUMNS if spec.tracks else [])


def _views(spec: DatasetSpec, chunk, seeds: list[int]) -> ViewBatch:
    """The views of a chunk's images from their seeds (a track dataset: the tracks' seeds, one per track)."""
    if spec.tracks:
        return ViewBatch.concatenate([t.views for t in _tracks(spec, chunk, seeds)])
    bins = {b.index: b for b in spec.bins}
    samplings = [ViewSampling(bins[b].range_for_split(split), spec.extent_px, spec.max_offset_px)
                 for _, b, split, _ in chunk]
    return sample_views(seeds, samplings, spec.camera, chunk[0][0].bounding_radius_m)  # a chunk is one object


def _tracks(spec: DatasetSpec, chunk, track_seeds: list[int]) -> list[Track]:
    """The tracks whose frames make up ``chunk`` (whole tracks, in order), one seed each; every split's tracks
    stay in their bin's operational range, so each frame routes to one network as in use."""
    bins = {b.index: b for b in spec.bins}
    heads = chunk[::spec.tracks.frames]
    return [draw_track(seed, spec.tracks, bins[b].operational_deg, spec.extent_px, spec.max_offset_px,
                       spec.camera, obj.bounding_radius_m) for (obj, b, _, _), seed in zip(heads, track_seeds)]


def _track_columns(spec: DatasetSpec, chunk, track_seeds: list[int]) -> list[dict]:
    """Per frame of ``chunk``: its track, frame, time and the track's seed and spin (``TRACK_COLUMNS``)."""
    rows = []
    for (_, _, _, index), track, seed in zip(chunk[::spec.tracks.frames], _tracks(spec, chunk, track_seeds),
                                             track_seeds):
        for f, t in enumerate(track.time_s):
            rows.append({"track": index // spec.tracks.frames, "frame": f, "time_s": repr(float(t)), "track_seed": seed,
                         "spin_rate_deg_s": repr(track.spin_rate_deg_s),
                         **{f"spin_axis_{a}": repr(float(track.spin_axis[k])) for k, a in enumerate("xyz")}})
    return rows


def centre_of_intensity(images: np.ndarray) -> np.ndarray:
    """Intensity-weighted centroid (u, v) in pixels of each image [N, H, W]; NaN for an all-dark image."""
    n, h, w = images.shape
    total = images.sum(axis=(1, 2))
    u = (images.sum(axis=1) * np.arange(w)).sum(axis=1)
    v = (images.sum(axis=2) * np.arange(h)).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.stack([u / total, v / total], axis=1)


def manifest_rows(spec: DatasetSpec, chunk, seeds: list[int], views: ViewBatch, rendered: RenderedViews) -> list[dict]:
    """Manifest rows for a rendered chunk: identity, geometry (camera frame), COI of the clean render."""
    cam = spec.camera
    center = cam.project(views.pos_cam)
    sun_uv = projected_sun_direction(views.pos_cam, views.sun_cam)
    coi = centre_of_intensity(rendered.radiance)
    quats = matrix_to_quat(views.r_cam_obj)
    ranges = np.linalg.norm(views.pos_cam, axis=1)
    phases = np.degrees(views.phase_rad)  # a property over the whole batch: computed once, not per row
    extents = cam.extent_px(np.array([obj.bounding_radius_m for obj, *_ in chunk]), ranges)
    rows = []
    for i, (obj, b, split, index) in enumerate(chunk):
        rows.append({
            "file": image_file(obj.name, b, split, index),
            "object": obj.name, "label": obj.label, "kind": obj.kind, "bin": b, "split": split, "index": index,
            "phase_deg": float(phases[i]), "range_m": float(ranges[i]), "extent_px": float(extents[i]),
            "center_u": center[i, 0], "center_v": center[i, 1], "coi_u": coi[i, 0], "coi_v": coi[i, 1],
            "sun_u": sun_uv[i, 0], "sun_v": sun_uv[i, 1],
            **{f"sun_{a}": views.sun_cam[i, k] for k, a in enumerate("xyz")},
            **{f"pos_{a}": views.pos_cam[i, k] for k, a in enumerate("xyz")},
            **{f"q_{a}": quats[i, k] for k, a in enumerate("wxyz")},
            "seed": seeds[i], "radiance_peak": float(rendered.radiance[i].max()),
            "bounding_radius_m": obj.bounding_radius_m,
        })
    return [{k: (repr(float(v)) if isinstance(v, (float, np.floating)) else v) for k, v in r.items()} for r in rows]


def _write_images(spec: DatasetSpec, rows: list[dict], rendered: RenderedViews, owner: str) -> None:
    root = spec.path
    peaks = rendered.radiance.reshape(len(rows), -1).max(axis=1)
    clean = np.rint(rendered.radiance / np.where(peaks > 0, peaks, 1.0)[:, None, None] * 65535)
    sensor_images = {s.name: s.apply(rendered.radiance, [sensor_rng(r["seed"], s.name) for r in rows])
                     for s in spec.sensors}
    for i, row in enumerate(rows):
        write_png(root / "clean" / row["file"], clean[i].astype(np.uint16), owner)
        write_png(root / "mask" / row["file"], np.rint(rendered.coverage[i] * 255).astype(np.uint8), owner)
        for name, images in sensor_images.items():
            write_png(root / name / row["file"], images[i], owner)


def _write_chunk(spec: DatasetSpec, chunk_id: int, rows: list[dict], rendered: RenderedViews, owner: str) -> None:
    """Images first, then the chunk's manifest part: the chunk counts as done only once that exists."""
    _write_images(spec, rows, rendered, owner)
    write_csv(_chunk_part(spec, chunk_id), rows, manifest_columns(spec), owner, durable=True)


def image_files(spec: DatasetSpec, file: str) -> list[Path]:
    """The files one manifest row stands for: clean render, mask and one image per sensor setting."""
    return [spec.path / folder / file for folder in ("clean", "mask", *(s.name for s in spec.sensors))]


def _chunk_on_disk(spec: DatasetSpec, chunk_id: int) -> bool:
    """Whether chunk ``chunk_id`` is done: its part exists and every file it lists is there and not empty.

    A part whose files are not all there (deleted, or lost in a crash) is removed, with the
    manifest it was merged into, so the chunk is rendered again.
    """
    part = _chunk_part(spec, chunk_id)
    if not part.exists():
        return False
    if all(f.is_file() and f.stat().st_size > 0 for row in read_csv(part) for f in image_files(spec, row["file"])):
        return True
    log.warning("%s: files of chunk %d are missing; rendering it again", spec.name, chunk_id)
    part.unlink(missing_ok=True)
    (spec.path / "manifest.csv").unlink(missing_ok=True)
    return False


Renderer = Callable[[ViewBatch], RenderedViews]


def make_renderer(obj: CatalogObject, camera: PinholeCamera, spp: int, variant: str) -> Renderer:
    """Batched renderer on vectorised variants, one ``mi.render`` per view on the scalar variant."""
    if is_vectorized(variant):
        scene = object_scene(obj)
        return lambda views: render_views_batched(scene, camera, views, spp, obj.bounding_radius_m)
    return ReferenceRenderer(obj, camera, spp).render


def _render_chunk_lit(spec: DatasetSpec, chunk, renderer: Renderer) -> tuple[list[int], RenderedViews, int]:
    """A chunk's renders, every view lit (:func:`render_lit`), and the final seed of each view (a track dataset:
    of each track, redrawn whole), so every image still re-renders alone from its manifest row."""
    frames = spec.tracks.frames if spec.tracks else 1
    heads = chunk[::frames]  # the first image of each unit (view or track)

    def seed_of(i: int, attempt: int) -> int:
        obj, b, split, index = heads[i]
        return image_seed(spec.seed, obj.name, b, split, index // frames, attempt)

    def render(units: list[int], seeds: list[int]) -> RenderedViews:
        return renderer(_views(spec, [chunk[i * frames + f] for i in units for f in range(frames)], seeds))

    def describe(i: int) -> str:
        obj, b, split, index = heads[i]
        return f"{obj.name}: bin {b} {split} {'track' if spec.tracks else 'image'} {index // frames}"

    return render_lit(len(heads), seed_of, render, describe, frames)


#: The lock entry that fixes how the work is cut (``plan``): not part of the bytes, but of the files' layout.
CHUNK_SIZE = "chunk_size"


def _check_lock(spec: DatasetSpec, lock: dict, overwrite: bool, owner: str) -> int:
    """Create the dataset folder with its lock, or check an existing one's lock against this job's;
    returns the dataset's chunk size (a new dataset's is ``spec.batch_size``)."""
    path = spec.path / "config.yaml"
    foreign = spec.path.is_dir() and not path.exists() and any(spec.path.iterdir())
    require(not foreign, f"{spec.path} exists and is not a prlearn dataset (no config.yaml); "
            "nothing was written or deleted there: choose another dataset.name or paths.renders")
    if overwrite and spec.path.exists():
        shutil.rmtree(spec.path)
    if not path.exists():
        atomic_write_text(path, yaml.safe_dump({**lock, CHUNK_SIZE: spec.batch_size}, sort_keys=True), owner,
                          durable=True)
        return spec.batch_size
    old = _read_lock(path)
    _require_same_lock(spec, old, lock)
    chunk_size = old.get(CHUNK_SIZE) or _chunk_size_of_parts(spec) or spec.batch_size
    if CHUNK_SIZE not in old:  # a dataset started before the chunk size was locked: lock the one its parts show
        atomic_write_text(path, yaml.safe_dump({**old, CHUNK_SIZE: chunk_size}, sort_keys=True), owner, durable=True)
    if chunk_size != spec.batch_size:
        log.info("%s: cut into the dataset's own chunks of %d images (render.batch_size=%d is used for new "
                 "datasets only)", spec.name, chunk_size, spec.batch_size)
    return int(chunk_size)


def _lock_of(spec: DatasetSpec, catalog: list[CatalogObject], variant: str) -> dict:
    """What a dataset's ``config.yaml`` locks: the spec, the variant, each mesh's fingerprint, the view rule."""
    return {**spec.lock(), "variant": variant, "catalog": {o.name: o.fingerprint() for o in catalog}, "views": LIT_VIEWS}


#: What to do about a dataset folder whose lock does not match: the scripts whose ``overwrite`` renders a dataset
#: again (train.py's deletes a run's checkpoints instead, so it is not named).
RENDER_AGAIN = ("render it again (overwrite=true in scripts/render.py, scripts/transfer.py or, for a run's test-only sets, "
                "scripts/evaluate.py; or delete the folder)")


def _require_same_lock(spec: DatasetSpec, old: dict, lock: dict) -> None:
    differing = sorted(k for k in (set(old) | set(lock)) - {CHUNK_SIZE} if old.get(k) != lock.get(k))
    require(not differing, f"dataset {spec.path} was rendered with a different config "
            f"(differs in: {', '.join(_describe_difference(k, old, lock) for k in differing)}); "
            f"{RENDER_AGAIN} or use another dataset.name")


def _read_lock(path: Path) -> dict:
    try:
        old = yaml.safe_load(path.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise PrlearnError(f"{path}: unreadable dataset lock ({first_line(exc)}); "
                           f"{RENDER_AGAIN}") from None
    require(isinstance(old, dict), f"{path}: not a dataset lock; {RENDER_AGAIN}")
    return old


def _chunk_size_of_parts(spec: DatasetSpec) -> int | None:
    """The chunk size the existing parts were cut with: their largest row count (exact: an object with fewer
    images than the chunk size is one chunk under any size at least as large)."""
    counts = [sum(1 for _ in open(p)) - 1 for p in (spec.path / "parts").glob("chunk_*.csv")]
    return max(counts) if counts else None


def _describe_difference(key: str, old: dict, new: dict) -> str:
    """A lock key that differs; for ``catalog`` also the objects whose meshes differ."""
    if key == "views":
        return "views (this dataset may hold views that see no lit surface, which are now drawn again)"
    if key != "catalog":
        return key
    if not isinstance(old.get(key), dict):
        return "catalog (the dataset predates mesh fingerprints)"
    before, now = old[key], new[key]
    changed = sorted(n for n in set(before) | set(now) if before.get(n) != now.get(n))
    return f"catalog meshes of {', '.join(changed)}"


def _chunk_part(spec: DatasetSpec, chunk_id: int) -> Path:
    return spec.path / "parts" / f"chunk_{chunk_id:06d}.csv"


@dataclass(frozen=True)
class RenderReport:
    """What a render job did: where, how many images, and whether the manifest is complete."""

    path: Path
    rendered: int
    skipped: int
    complete: bool
    variant: str
    redrawn: int = 0  # views drawn again because they saw no lit surface (``render_lit``)


def render_dataset(spec: DatasetSpec, shard: int = 0, num_shards: int = 1, overwrite: bool = False,
                   progress: bool = True, verify: bool = True) -> RenderReport:
    """Render (or resume) shard ``shard`` of ``num_shards`` of a dataset; merge when every chunk is done.

    ``verify``: check every file of each finished chunk and render again what is missing
    (about 0.25 ms an image on 2 cores); without it, a chunk with a manifest part counts as done.
    """
    require(num_shards >= 1 and 0 <= shard < num_shards,
            f"shard: need 0 <= shard < num_shards, got {shard}/{num_shards}")
    catalog = select_objects(load_catalog(spec.catalog_path), list(spec.objects))
    for obj in catalog:  # before the lock is written: a corrected catalog must not be refused as another config
        for material in obj.material_names:
            bsdf_dict(material)
    if not (spec.path / "config.yaml").is_file():
        _require_room(spec, len(catalog))
    variant = use_variant(spec.variant)
    owner = f"shard{shard}of{num_shards}"
    # Beside the dataset folder, so that overwrite=true, which deletes the folder, keeps it.
    with job_lock(spec.path.parent / f".{spec.name}.{owner}.lock", f"dataset.name: {spec.path} ({owner})"):
        return _render_shard(spec, catalog, variant, owner, shard, num_shards, overwrite, progress, verify)


def _render_shard(spec: DatasetSpec, catalog: list, variant: str, owner: str, shard: int, num_shards: int,
                  overwrite: bool, progress: bool, verify: bool) -> RenderReport:
    """:func:`render_dataset` once this job holds the shard's lock: only a dead job's temporaries are removed."""
    lock = _lock_of(spec, catalog, variant)
    chunk_size = _check_lock(spec, lock, overwrite and shard == 0, owner)
    remove_stale_temporaries(spec.path, owner)
    chunks = plan(spec, catalog, chunk_size)
    mine = [(cid, c) for cid, c in enumerate(chunks) if cid % num_shards == shard]
    todo = [(cid, c) for cid, c in mine
            if not (_chunk_on_disk(spec, cid) if verify else _chunk_part(spec, cid).exists())]
    total, rendered = sum(len(c) for _, c in mine), sum(len(c) for _, c in todo)
    with tqdm(total=total, initial=total - rendered, desc=f"render {spec.name}", unit="img",
              disable=not progress) as bar:
        redrawn = _render_chunks(spec, todo, variant, bar.update, owner)
    if redrawn:
        unit = "tracks with a frame" if spec.tracks else "views"
        log.info("%s: %d redraws of %s that saw no lit surface, among %d views", spec.name, redrawn, unit, rendered)
    # A manifest is merged once every part exists, and parts are only written while one is missing: with
    # nothing rendered here and a manifest present, it already lists every part.
    merged = not todo and (spec.path / "manifest.csv").is_file() and _manifest_holds(spec)
    if not merged and merge_manifest(spec, len(chunks), owner):
        try:  # the merged manifest against the config: a damaged part is found here
            StoredDataset.open(spec.path)
        except PrlearnError as exc:
            (spec.path / "manifest.csv").unlink()  # so the dataset does not count as complete
            raise PrlearnError(f"{exc.args[0].split('; ')[0]}, merged from the chunks' parts in {spec.path / 'parts'}; "
                               "render the dataset again with overwrite=true") from None
        merged = True
    return RenderReport(spec.path, rendered, total - rendered, merged, variant, redrawn)


def _manifest_holds(spec: DatasetSpec) -> bool:
    """Whether the existing manifest agrees with the dataset's config; a damaged one (a row lost, added or edited)
    is removed, with a warning, so that it is merged again from the chunks' parts."""
    try:
        StoredDataset.open(spec.path)
        return True
    except PrlearnError as exc:
        log.warning("%s; merging the manifest again from the chunks' parts", exc)
        (spec.path / "manifest.csv").unlink()
        return False


def _render_chunks(spec: DatasetSpec, todo: list, variant: str, done: Callable[[int], object], owner: str) -> int:
    """Render chunks in order; a writer thread applies the sensors and writes each chunk's files.

    Sensor stages and PNG writes of one chunk overlap the rendering of the next (both release
    the GIL); at most two chunks wait for the writer, so memory stays flat.
    """
    renderers: dict[str, Renderer] = {}
    redrawn_total = 0
    with ThreadPoolExecutor(max_workers=1) as writer:
        pending: list[tuple[Future, int]] = []
        for cid, chunk in todo:
            obj = chunk[0][0]
            if obj.name not in renderers:
                renderers = {obj.name: make_renderer(obj, spec.camera, spec.spp, variant)}  # one scene at a time
            seeds, rendered, redrawn = _render_chunk_lit(spec, chunk, renderers[obj.name])
            views = _views(spec, chunk, seeds)
            redrawn_total += redrawn
            rows = manifest_rows(spec, chunk, views.seeds.tolist(), views, rendered)
            if spec.tracks:
                rows = [{**row, **extra} for row, extra in zip(rows, _track_columns(spec, chunk, seeds))]
            pending.append((writer.submit(_write_chunk, spec, cid, rows, rendered, owner), len(chunk)))
            while len(pending) > 2 or (pending and pending[0][0].done()):
                future, n = pending.pop(0)
                future.result()
                done(n)
        for future, n in pending:
            future.result()
            done(n)
    return redrawn_total


def merge_manifest(spec: DatasetSpec, num_chunks: int, owner: str = "merge") -> bool:
    """Write ``manifest.csv`` from every chunk's part if all exist; returns whether it did.

    The manifest declares the dataset complete: every image is flushed to disk first
    (``os.sync``, one call instead of an ``fsync`` per file) and the manifest itself durably.
    """
    parts = [_chunk_part(spec, cid) for cid in range(num_chunks)]
    if not all(p.exists() for p in parts):
        return False
    os.sync()
    with atomic_writer(spec.path / "manifest.csv", "w", owner, durable=True) as out:  # streamed: memory flat
        out.write(",".join(manifest_columns(spec)) + "\n")
        for p in parts:
            with open(p, newline="") as f:
                next(f)  # each part's own header
                out.writelines(f)
    return True


def _require_room(spec: DatasetSpec, objects: int) -> None:
    """A one-line error, before anything is written, when a new dataset cannot fit on its disk: its sensor images
    alone take at least a byte a pixel (sky noise does not compress below that in a 16-bit PNG)."""
    images = objects * len(spec.bins) * spec.images_per_object_per_bin * (spec.tracks.frames if spec.tracks else 1)
    least = images * len(spec.sensors) * spec.camera.width * spec.camera.height
    existing = next(p for p in (spec.path, *spec.path.parents) if p.exists())
    free = shutil.disk_usage(existing).free
    require(least < free, f"dataset.images_per_object_per_bin: {images:,} images of {spec.camera.width} x "
            f"{spec.camera.height} px take at least {least / 1e9:,.1f} GB, and {existing} has {free / 1e9:,.1f} GB free")


def ensure_dataset(spec: DatasetSpec, progress: bool = True, overwrite: bool = False) -> Path:
    """The dataset of ``spec``, rendered first if it is missing or unfinished; returns its folder.

    An existing dataset is only used when its ``config.yaml`` matches the spec (otherwise
    the render step's one-line error says what differs; ``overwrite``: render it again instead);
    finished chunks are skipped without checking their files (the reader names a missing file
    and ``render.py`` restores it).
    """
    report = render_dataset(spec, overwrite=overwrite, progress=progress, verify=False)
    if report.rendered:
        log.info("rendered %d images into %s", report.rendered, spec.path)
    return spec.path


def wait_for_dataset(spec: DatasetSpec, poll_s: float = 2.0, timeout_s: float = 24 * 3600.0) -> Path:
    """The dataset of ``spec`` once another process (rank 0 of a data-parallel job) has finished it.

    Waits for its ``manifest.csv`` (written last, when every chunk is done), then checks it
    against the spec as :func:`ensure_dataset` does, without rendering or removing anything.
    """
    start = time.monotonic()
    while not (spec.path / "manifest.csv").is_file():
        require(time.monotonic() - start < timeout_s,
                f"dataset.name: {spec.path} was not finished by rank 0 within {timeout_s:.0f} s")
        time.sleep(poll_s)
    catalog = select_objects(load_catalog(spec.catalog_path), list(spec.objects))
    _require_same_lock(spec, _read_lock(spec.path / "config.yaml"), _lock_of(spec, catalog, use_variant(spec.variant)))
    return spec.path
