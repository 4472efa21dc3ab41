"""The shape-from-silhouette study: accuracy versus number of views and apparent extent (seed 000, Fig. 4 progression).

For each object, method (``sphere`` carving, ``voxel`` hull), extent and number of views,
the silhouettes are the first ``views`` of one seeded set rendered at that extent, so
more views only ever add constraints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from prlearn.catalog import CatalogObject, load_catalog, select_objects
from prlearn.errors import require
from prlearn.shape.carving import EmptyHull, Views, sphere_carving, voxel_hull
from prlearn.shape.metrics import chamfer_fraction, volumetric_iou
from prlearn.shape.silhouettes import silhouette_views

METHODS = ("sphere", "voxel")
RESULT_COLUMNS = ["object", "kind", "method", "views", "extent_px", "iou", "chamfer"]


@dataclass(frozen=True)
class SfsConfig:
    """Settings of ``scripts/sfs.py`` (``conf/sfs.yaml``)."""

    objects: tuple[str, ...] = ("bennu", "itokawa", "eros", "ryugu", "cassini", "hubble")
    methods: tuple[str, ...] = METHODS  # sphere carving (star-shaped) and the voxel visual hull
    views: tuple[int, ...] = (1, 3, 14, 30, 50)  # the seed's Fig. 4 progression (1, 3, 14, 50) and the goal's 30
    extent_px: tuple[float, ...] = (16.0, 32.0, 48.0)  # apparent bounding-sphere diameter of the silhouettes
    seed: int = 0
    spp: int = 16  # samples per pixel of the coverage masks
    variant: str = "auto"
    sphere_subdivisions: int = 4  # 2,562 carving directions
    radial_steps: int = 160
    voxel_resolution: int = 64
    iou_resolution: int = 96  # voxels across the true bounding diameter for the IoU

    def __post_init__(self) -> None:
        require(set(self.methods) <= set(METHODS), f"sfs.methods: must be among {METHODS}, got {self.methods}")
        require(all(v >= 1 for v in self.views), "sfs.views: at least one view")


def _subset(views: Views, n: int) -> Views:
    return Views(views.masks[:n], views.r_cam_obj[:n], views.t_cam[:n], views.camera)


def reconstruct(views: Views, method: str, max_radius: float, config: SfsConfig):
    if method == "sphere":
        return sphere_carving(views, max_radius, config.sphere_subdivisions, config.radial_steps)
    return voxel_hull(views, max_radius, config.voxel_resolution)[1]


def run_sfs(config: SfsConfig, progress: bool = True, catalog: list[CatalogObject] | None = None) -> list[dict]:
    """All result rows (``RESULT_COLUMNS``) for the objects of ``catalog`` (the built-ins when None)."""
    catalog = {o.name: o for o in select_objects(catalog or load_catalog(), list(config.objects), "sfs.objects")}
    rows = []
    jobs = [(o, e) for o in config.objects for e in config.extent_px]
    for name, extent in tqdm(jobs, desc="shape from silhouette", disable=not progress):
        obj = catalog[name]
        all_views = silhouette_views(obj, max(config.views), extent, config.seed, config.spp, config.variant)
        for n in config.views:
            for method in config.methods:
                iou, chamfer = _accuracy(_subset(all_views, n), method, obj, config)
                rows.append({"object": name, "kind": obj.kind, "method": method, "views": n, "extent_px": extent,
                             "iou": iou, "chamfer": chamfer})
    return rows


def _accuracy(views: Views, method: str, obj: CatalogObject, config: SfsConfig) -> tuple[float, float]:
    """IoU and Chamfer fraction of the reconstruction from ``views``; an empty hull is IoU 0, Chamfer NaN."""
    try:
        mesh = reconstruct(views, method, 1.25 * obj.bounding_radius_m, config)
    except EmptyHull:
        return 0.0, float("nan")
    return volumetric_iou(mesh, obj.mesh, config.iou_resolution), chamfer_fraction(mesh, obj.mesh)


def median_by(rows: list[dict], kind: str, method: str, extent: float) -> tuple[list[int], list[float]]:
    """Views and median IoU over the objects of ``kind``."""
    views = sorted({r["views"] for r in rows})
    med = [float(np.median([r["iou"] for r in rows if (r["kind"], r["method"], r["extent_px"], r["views"])
                            == (kind, method, extent, v)] or [np.nan])) for v in views]
    return views, med
