"""Rendered check of the sphere closed forms: Mitsuba images of an analytic sphere at far range.

Mitsuba's own ``sphere`` shape (exact normals, no facets) with the catalog's ``lambert``
(Mitsuba ``diffuse``) or ``regolith`` (the Lommel-Seeliger plugin) material, a directional
sun and the ``direct`` integrator, seen by the perspective sensor of
:func:`prlearn.render.scene.set_reference_view` at range d = ``range_over_radius`` x R, so
the only departures from the orthographic closed form are the O(R/d) perspective term
(:mod:`prlearn.coi.perspective`), pixel sampling and Monte Carlo noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import mitsuba as mi
import numpy as np

from prlearn.coi.sphere import centroid_offset, check_phase
from prlearn.geometry.camera import PinholeCamera
from prlearn.render.materials import bsdf_dict
from prlearn.render.scene import set_reference_view
from prlearn.render.variant import use_variant

#: The catalog material whose BSDF renders each law.
LAW_MATERIAL = {"lambert": "lambert", "lommel_seeliger": "regolith"}


@dataclass(frozen=True)
class RenderedSphereCheck:
    """Rendered and analytic offsets (apparent radii) per phase angle, and their relative difference."""

    law: str
    phase_deg: np.ndarray
    rendered: np.ndarray
    analytic: np.ndarray

    @property
    def relative_error(self) -> np.ndarray:
        return (self.rendered - self.analytic) / self.analytic


def sphere_scene(law: str, camera: PinholeCamera, spp: int) -> mi.Scene:
    """A unit analytic sphere with the BSDF of ``law``, a sun and a perspective sensor of ``camera``'s intrinsics."""
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective", "fov_axis": "x", "fov": float(np.degrees(camera.fov_x_rad)),
            "near_clip": 1e-2, "far_clip": 1e9,
            "sampler": {"type": "independent", "sample_count": spp},
            "film": {"type": "hdrfilm", "width": camera.width, "height": camera.height,
                     "rfilter": {"type": "box"}, "pixel_format": "rgb"},
        },
        "sun": {"type": "directional", "direction": [0.0, 0.0, -1.0], "irradiance": 1.0},
        "target": {"type": "sphere", "radius": 1.0, "bsdf": mi.load_dict(bsdf_dict(LAW_MATERIAL[law]))},
    })


def render_sphere_offsets(law: str, phase_deg, size_px: float = 160.0, range_over_radius: float = 1000.0,
                          spp: int = 64, variant: str = "auto") -> RenderedSphereCheck:
    """Render the sphere at each phase angle (sun toward +u) and measure its COI offset in apparent radii."""
    use_variant(variant)
    width = int(np.ceil(size_px * 1.2 / 2) * 2)
    focal_px = size_px / 2 * np.sqrt(range_over_radius**2 - 1)  # limb radius = fx R / sqrt(d^2 - R^2)
    camera = PinholeCamera(width=width, height=width, focal_length_m=focal_px * 1e-5, pixel_pitch_m=1e-5)
    scene = sphere_scene(law, camera, spp)
    degrees = np.atleast_1d(np.asarray(phase_deg, dtype=float))
    phases = check_phase(np.radians(degrees), "phase_deg")
    rendered = []
    for i, g in enumerate(phases):
        set_reference_view(scene, np.eye(3), np.array([0.0, 0.0, range_over_radius]),
                           np.array([np.sin(g), 0.0, -np.cos(g)]))
        image = np.asarray(mi.render(scene, seed=i), dtype=float).mean(axis=-1)
        u = np.arange(camera.width) - camera.cx
        rendered.append((image.sum(axis=0) @ u) / image.sum() / (size_px / 2))
    return RenderedSphereCheck(law, degrees, np.array(rendered), centroid_offset(phases, law))
