"""Shape from silhouette (seed 000, section 2.2): sphere carving and a voxel visual hull.

Inputs are silhouettes [V, H, W] as coverage fractions in [0, 1] (the share of each
pixel's area the object covers; a boolean mask is coverage 0 / 1) with, per view, the
pinhole camera and the pose of the object in the camera frame (R_cam_obj [V, 3, 3],
t_cam [V, 3]: known relative attitude, as in the seed). A point of the object frame is
*consistent* when it projects inside every silhouette (points projecting outside a frame
are inconsistent); "inside" is the coverage bilinearly interpolated at the projection being
>= ``inside_level`` (default :data:`INSIDE_LEVEL`).

Why coverage and not a mask: a pixel's coverage is the box-filtered silhouette, which
crosses 1/2 within about 0.1 px of a straight boundary, while a mask thresholded per pixel
puts the boundary anywhere within half a pixel. The visual hull is an intersection, so
each view's boundary error inward accumulates as views are added: with masks, the median
IoU at 16 px fell from 0.85 at 14 views to 0.77 at 50. With coverage the per-view error is
small and of either sign, and ``inside_level`` below 1/2 (an outward margin of a fraction
of a pixel) keeps every view's silhouette a superset of the true one, so more views only
remove volume that is not the object's. The default 0.35 clears both errors of a rendered
boundary: the interpolated coverage at a straight edge lies within 0.44-0.56, and the
renderer's 16 samples per pixel add a standard deviation of about 0.12 at a half-covered
pixel (measured: docs/shape.md).

- Sphere carving, for objects whose extent is single-valued along each ray from the
  origin (star-shaped about the centre of mass): for each direction of an icosphere, the
  largest radius r such that every point r' d with r' <= r is consistent, found on a
  ladder of ``radial_steps`` radii up to ``max_radius``; the icosphere's faces make the
  result a watertight star-shaped mesh.
- Voxel visual hull, for any shape: the consistent voxel centres of an N^3 grid over
  [-max_radius, max_radius]^3, and its surface by marching cubes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from skimage.measure import marching_cubes

from prlearn.errors import PrlearnError, require
from prlearn.geometry.camera import PinholeCamera

#: Interpolated coverage at and above which a projection counts as inside a silhouette.
INSIDE_LEVEL = 0.35


class EmptyHull(PrlearnError):
    """No grid point projects inside every silhouette: inconsistent poses, or an object whose every part is
    thinner than about a pixel in some view (Voyager at 16 px: a 1 px bus, a 2 px dish, a 13 m boom)."""


@dataclass(frozen=True)
class Views:
    """Silhouettes [V, H, W] as coverage in [0, 1] (bool masks: 0 / 1) and the object's pose in each camera frame."""

    masks: np.ndarray
    r_cam_obj: np.ndarray
    t_cam: np.ndarray
    camera: PinholeCamera

    def __post_init__(self) -> None:
        masks = np.asarray(self.masks, dtype=np.float32)
        require(masks.ndim == 3 and len(masks) >= 1, "views: need masks [V, H, W] with at least one view")
        require(bool(np.all((masks >= 0) & (masks <= 1))), "views: masks must be coverage fractions in [0, 1]")
        require(masks.shape[1:] == (self.camera.height, self.camera.width),
                f"views: masks are {masks.shape[1:]}, the camera is {(self.camera.height, self.camera.width)}")
        require(self.r_cam_obj.shape == (len(masks), 3, 3) and self.t_cam.shape == (len(masks), 3),
                "views: one pose (R [3, 3], t [3]) per silhouette")
        require(bool(np.all(self.t_cam[:, 2] > 0)), "views: the object must be in front of every camera (t_z > 0)")
        empty = np.flatnonzero(~(masks.reshape(len(masks), -1) > 0).any(axis=1))
        require(len(empty) == 0, f"views: silhouette {empty[:5].tolist()} is empty (no object pixel)")
        orthonormal = np.abs(np.einsum("nij,nkj->nik", self.r_cam_obj, self.r_cam_obj) - np.eye(3)).max() < 1e-6
        require(bool(orthonormal), "views: R_cam_obj must be rotation matrices")
        object.__setattr__(self, "masks", masks)


def _bilinear(mask: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Coverage [H, W] interpolated at (u, v) pixels (pixel centres at integers); zero beyond the frame.

    The frame is padded with one ring of zeros and positions are clipped into the padding,
    so a point projecting beyond the frame reads 0, not the edge row or column.
    """
    h, w = mask.shape
    padded = np.pad(mask.astype(float), 1)
    x, y = np.clip(u + 1, 0, w + 1), np.clip(v + 1, 0, h + 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    x1, y1 = np.minimum(x0 + 1, w + 1), np.minimum(y0 + 1, h + 1)
    return ((1 - fx) * (1 - fy) * padded[y0, x0] + fx * (1 - fy) * padded[y0, x1]
            + (1 - fx) * fy * padded[y1, x0] + fx * fy * padded[y1, x1])


def consistent(points: np.ndarray, views: Views, inside_level: float = INSIDE_LEVEL) -> np.ndarray:
    """[P] True where object-frame points [P, 3] project inside every silhouette (coverage >= ``inside_level``)."""
    require(0 < inside_level <= 1, f"inside_level: must be in (0, 1], got {inside_level}")
    ok = np.ones(len(points), dtype=bool)
    for mask, r, t in zip(views.masks, views.r_cam_obj, views.t_cam):
        p = points[ok] @ r.T + t
        uv = views.camera.project(p)
        hit = (p[:, 2] > 0) & (_bilinear(mask, uv[:, 0], uv[:, 1]) >= inside_level)
        ok[np.flatnonzero(ok)[~hit]] = False
    return ok


def sphere_carving(views: Views, max_radius: float, subdivisions: int = 4, radial_steps: int = 256,
                   inside_level: float = INSIDE_LEVEL) -> trimesh.Trimesh:
    """Star-shaped mesh: per icosphere direction, the largest radius consistent with every silhouette."""
    require(max_radius > 0, f"max_radius: must be > 0, got {max_radius}")
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    d = np.asarray(sphere.vertices)
    radii = max_radius * (np.arange(1, radial_steps + 1) / radial_steps)
    points = (d[:, None, :] * radii[None, :, None]).reshape(-1, 3)
    inside = consistent(points, views, inside_level).reshape(len(d), radial_steps)
    first_out = np.where(inside.all(axis=1), radial_steps, np.argmin(inside, axis=1))
    r = np.where(first_out > 0, radii[np.maximum(first_out - 1, 0)], 0.25 * radii[0])
    return trimesh.Trimesh(d * r[:, None], sphere.faces, process=False)


def voxel_hull(views: Views, max_radius: float, resolution: int = 64,
               inside_level: float = INSIDE_LEVEL) -> tuple[np.ndarray, trimesh.Trimesh]:
    """Occupancy [N, N, N] of the visual hull on a grid over [-R, R]^3 and its marching-cubes surface."""
    require(resolution >= 8, f"resolution: need >= 8 voxels across, got {resolution}")
    centres = -max_radius + (np.arange(resolution) + 0.5) * (2 * max_radius / resolution)
    grid = np.stack(np.meshgrid(centres, centres, centres, indexing="ij"), axis=-1).reshape(-1, 3)
    occupancy = consistent(grid, views, inside_level).reshape((resolution,) * 3)
    if not occupancy.any():
        raise EmptyHull("views: no voxel centre lies inside every silhouette (inconsistent poses, or parts"
                        f" thinner than a pixel in some view); grid {resolution}^3 over +-{max_radius:.3g} m")
    padded = np.pad(occupancy, 1).astype(float)
    spacing = 2 * max_radius / resolution
    v, f, _, _ = marching_cubes(padded, 0.5, spacing=(spacing,) * 3)
    return occupancy, trimesh.Trimesh(v - max_radius - 0.5 * spacing, f, process=False)
