"""Silhouettes of a catalog object from the renderer: known attitudes, the object on the boresight.

The silhouette is the renderer's per-pixel coverage (the fraction of pixel samples that hit
the object), kept as a fraction for sub-pixel carving: the whole silhouette, lit or not. A
threshold on the stored image would miss the unlit part at non-zero phase angle, so it is
not used for carving here.
Views: ``n`` Haar-random attitudes (seeded), the object at the range where its bounding
sphere spans ``extent_px``; the camera is the dataset camera scaled so the frame is
``frame_margin`` x the extent.
"""

from __future__ import annotations

import numpy as np

from prlearn.catalog import CatalogObject
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.rotations import random_rotations
from prlearn.render.dataset import make_renderer
from prlearn.render.variant import use_variant
from prlearn.render.views import ViewBatch
from prlearn.shape.carving import Views


def silhouette_views(obj: CatalogObject, n: int, extent_px: float, seed: int = 0, spp: int = 16,
                     variant: str = "auto", frame_margin: float = 1.25) -> Views:
    """``n`` rendered silhouettes of ``obj`` at ``extent_px`` with their known poses."""
    variant = use_variant(variant)
    size = int(np.ceil(extent_px * frame_margin / 2) * 2) + 2
    camera = PinholeCamera(width=size, height=size, focal_length_m=0.1, pixel_pitch_m=10e-6)
    distance = float(camera.range_for_extent(obj.bounding_radius_m, extent_px))
    rng = np.random.default_rng(seed)
    r = random_rotations(rng, n)
    t = np.tile([0.0, 0.0, distance], (n, 1))
    sun = np.tile([0.0, 0.0, -1.0], (n, 1))  # irrelevant to the coverage mask
    views = ViewBatch(r, t, sun, np.arange(n, dtype=np.uint64) + 1000 * seed)
    coverage = make_renderer(obj, camera, spp, variant)(views).coverage
    return Views(coverage, r, t, camera)
