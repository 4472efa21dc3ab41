"""One ``mi.render`` call per view: Mitsuba's own ``direct`` integrator and perspective sensor.

The reference against which the batched renderer is checked, the baseline of
``scripts/bench_render.py``, and the renderer on the scalar variant (no libLLVM), where
wide ray arrays are not available. Its Monte Carlo pattern differs from the batched
renderer's, so the two agree statistically, not bit for bit.
"""

from __future__ import annotations

import mitsuba as mi
import numpy as np

from prlearn.catalog import CatalogObject
from prlearn.geometry.camera import PinholeCamera
from prlearn.render.raycast import RenderedViews
from prlearn.render.scene import reference_scene, set_reference_view
from prlearn.render.views import ViewBatch


class ReferenceRenderer:
    """Renders views of one object one ``mi.render`` at a time; built once per object."""

    def __init__(self, obj: CatalogObject, camera: PinholeCamera, spp: int, with_coverage: bool = True):
        self.scene = reference_scene(obj, camera, spp)
        self.coverage_scene = reference_scene(obj, camera, spp, coverage=True) if with_coverage else None

    def _render(self, scene: mi.Scene, views: ViewBatch, i: int) -> np.ndarray:
        set_reference_view(scene, views.r_cam_obj[i], views.pos_cam[i], views.sun_cam[i])
        image = np.asarray(mi.render(scene, seed=int(views.seeds[i] % (2**32))), dtype=np.float32)
        return image.mean(axis=-1)

    def render(self, views: ViewBatch) -> RenderedViews:
        radiance = np.stack([self._render(self.scene, views, i) for i in range(len(views))])
        if self.coverage_scene is None:
            coverage = np.zeros_like(radiance)
        else:
            background = np.stack([self._render(self.coverage_scene, views, i) for i in range(len(views))])
            coverage = np.clip(1.0 - background, 0.0, 1.0)
        return RenderedViews(radiance, coverage)
