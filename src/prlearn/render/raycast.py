"""Batched direct-illumination renderer for many views of one object in one pass.

Mitsuba's ``batch`` sensor renders many cameras of one scene, but the sun is part of the
scene; here every view needs its own attitude and sun. So rays for all views are built at
once (one wide Dr.Jit array: view x pixel x sample) in the object frame, intersected with
Mitsuba's ray tracer, tested for shadow toward each view's sun, and shaded with the hit
shape's Mitsuba BSDF (built-ins or the Lommel-Seeliger plugin):

    L = E_sun * f(wi, wo) * cos(theta_o)     (direct sunlight only, no interreflection)

with E_sun = 1 (irradiance normal to the sun). Pixel samples are uniform inside the
pixel (a box filter). The sample pattern of view i comes from a PCG32 stream seeded by
``views.seeds[i]`` and the sample's index within the view, so an image does not depend
on which other views share its pass: any subset re-renders bit-identically.
"""

from __future__ import annotations

from dataclasses import dataclass

import drjit as dr
import mitsuba as mi
import numpy as np

from prlearn.geometry.camera import PinholeCamera
from prlearn.render.views import ViewBatch


@dataclass(frozen=True)
class RenderedViews:
    """Radiance images [N, H, W] (float32, W/m^2/sr for unit sun irradiance) and coverage [N, H, W] in [0, 1]."""

    radiance: np.ndarray
    coverage: np.ndarray


def _per_view(values: np.ndarray, view: mi.UInt32, width: int) -> list:
    flat = mi.Float(np.ascontiguousarray(values, dtype=np.float32).ravel())
    return [dr.gather(mi.Float, flat, view * width + k) for k in range(width)]


def footprint_pixels(camera: PinholeCamera, views: ViewBatch, bounding_radius_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Pixels that can see the object: per view, the square around the projected bounding sphere.

    Returns (view index, pixel index = v * W + u) for every such pixel. Only these pixels
    get rays; at 8-48 px extents in a 64 x 64 frame this skips most of the image.
    """
    center = camera.project(views.pos_cam)
    radius = camera.extent_px(bounding_radius_m, np.linalg.norm(views.pos_cam, axis=1)) / 2.0 + 1.5
    lo = np.clip(np.floor(center - radius[:, None]), 0, [camera.width - 1, camera.height - 1]).astype(int)
    hi = np.clip(np.ceil(center + radius[:, None]), 0, [camera.width - 1, camera.height - 1]).astype(int)
    columns = hi[:, 0] - lo[:, 0] + 1
    counts = columns * (hi[:, 1] - lo[:, 1] + 1)
    views_idx = np.repeat(np.arange(len(lo)), counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)  # row-major within the square
    u = lo[views_idx, 0] + local % columns[views_idx]
    v = lo[views_idx, 1] + local // columns[views_idx]
    return views_idx, v * camera.width + u


def render_views_batched(scene: mi.Scene, camera: PinholeCamera, views: ViewBatch, spp: int,
                         bounding_radius_m: float) -> RenderedViews:
    """Render all ``views`` of the object scene in one vectorised pass (LLVM or CUDA variants)."""
    n, h, w = len(views), camera.height, camera.width
    view_np, pixel_np = footprint_pixels(camera, views, bounding_radius_m)
    sample = dr.arange(mi.UInt32, view_np.size * spp)
    ray_pixel = sample // spp
    view = dr.gather(mi.UInt32, mi.UInt32(view_np.astype(np.uint32)), ray_pixel)
    pixel = dr.gather(mi.UInt32, mi.UInt32(pixel_np.astype(np.uint32)), ray_pixel)
    seeds = mi.UInt64(views.seeds.astype(np.uint64))
    local = mi.UInt64(pixel * spp + (sample - ray_pixel * spp))  # index within the view
    rng = mi.PCG32(view_np.size * spp)
    rng.seed(dr.gather(mi.UInt64, seeds, view), local)  # seed() has no per-lane offset, unlike PCG32(...)
    u = mi.Float(pixel % w) + rng.next_float32() - 0.5
    v = mi.Float(pixel // w) + rng.next_float32() - 0.5

    # Ray direction in the camera frame, then rotated into the object frame: d_obj = R^T d_cam.
    d_cam = dr.normalize(mi.Vector3f((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fx, 1.0))
    r = _per_view(views.r_cam_obj.reshape(n, 9), view, 9)
    d_obj = mi.Vector3f(r[0] * d_cam.x + r[3] * d_cam.y + r[6] * d_cam.z,
                        r[1] * d_cam.x + r[4] * d_cam.y + r[7] * d_cam.z,
                        r[2] * d_cam.x + r[5] * d_cam.y + r[8] * d_cam.z)
    # Camera centre in the object frame is -R^T pos; start rays just outside the bounding
    # sphere so float32 keeps its precision at long range.
    origin = np.einsum("nji,nj->ni", views.r_cam_obj, -views.pos_cam)
    start = np.maximum(np.linalg.norm(views.pos_cam, axis=1) - 2.0 * bounding_radius_m, 0.0)
    o = mi.Point3f(*_per_view(origin, view, 3))
    t0 = _per_view(start[:, None], view, 1)[0]
    sun = mi.Vector3f(*_per_view(np.einsum("nji,nj->ni", views.r_cam_obj, views.sun_cam), view, 3))

    si = scene.ray_intersect(mi.Ray3f(o + t0 * d_obj, d_obj))
    hit = si.is_valid()
    lit = hit & ~scene.ray_test(si.spawn_ray(sun), hit)
    value = si.bsdf().eval(mi.BSDFContext(), si, si.to_local(sun), lit)
    grey = dr.select(lit, (value.x + value.y + value.z) / 3.0, 0.0)
    covered = mi.Float(hit)
    dr.eval(grey, covered)

    target = np.repeat(view_np * (h * w) + pixel_np, spp)
    radiance = np.bincount(target, np.asarray(grey), minlength=n * h * w) / spp
    coverage = np.bincount(target, np.asarray(covered), minlength=n * h * w) / spp
    del si, hit, lit, value, grey, covered
    dr.flush_malloc_cache()  # every pass has its own ray count: don't let cached blocks of each size pile up
    return RenderedViews(radiance.reshape(n, h, w).astype(np.float32), coverage.reshape(n, h, w).astype(np.float32))
