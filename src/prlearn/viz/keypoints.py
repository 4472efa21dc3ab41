"""Pictures of mesh keypoints like the seed's Fig. 2: the mesh rendered with Mitsuba, keypoints as red spheres.

Each keypoint is a red diffuse sphere whose diameter is its scale (a length), on a grey
diffuse mesh lit by a key and a fill directional light (no environment light, so the
only noise is pixel jitter); pinhole camera along ``view`` from the centre of the mesh's
bounding box, up = +y unless ``view`` is close to it (mesh files are mostly y-up).
"""

from __future__ import annotations

from pathlib import Path

import mitsuba as mi
import numpy as np

from prlearn.files import write_png
from prlearn.keypoints.keypoint_set import Keypoints
from prlearn.render.scene import mitsuba_mesh
from prlearn.render.variant import use_variant


def _look_from(direction: np.ndarray, centre: np.ndarray, distance: float) -> mi.ScalarTransform4f:
    d = np.asarray(direction, dtype=float)
    d /= np.linalg.norm(d)
    up = [0.0, 1.0, 0.0] if abs(d[1]) < 0.9 else [0.0, 0.0, 1.0]
    return mi.ScalarTransform4f().look_at(origin=list(centre + distance * d), target=list(centre), up=up)


def keypoint_scene(vertices, faces, keypoints: Keypoints, size_px: int, spp: int, view=(0.4, 0.3, 1.0),
                   max_spheres: int = 2000) -> mi.Scene:
    v = np.asarray(vertices, dtype=float)
    centre = 0.5 * (v.min(0) + v.max(0))
    radius = float(np.linalg.norm(v - centre, axis=1).max())
    red = mi.load_dict({"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.05, 0.05]}})
    spheres = {f"kp{i}": {"type": "sphere", "center": list(map(float, p)), "radius": float(max(s / 2, 1e-6)),
                          "bsdf": red}
               for i, (p, s) in enumerate(zip(keypoints.positions[:max_spheres], keypoints.scales[:max_spheres]))}
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct"},
        "sensor": {"type": "perspective", "fov": 30.0, "to_world": _look_from(view, centre, 4.2 * radius),
                   "sampler": {"type": "independent", "sample_count": spp},
                   "film": {"type": "hdrfilm", "width": size_px, "height": size_px, "rfilter": {"type": "box"}}},
        "key": {"type": "directional", "direction": list(-np.array([0.8, 1.0, 1.2]) * np.sign(view[2] or 1)),
                "irradiance": 2.5},
        "fill": {"type": "directional", "direction": list(-np.array([-1.0, -0.3, 0.6])), "irradiance": 0.6},
        "mesh": mitsuba_mesh("mesh", v, np.asarray(faces), "dish"),
        **spheres,
    })


def render_keypoints(vertices, faces, keypoints: Keypoints, path: Path, size_px: int = 512, spp: int = 32,
                     view=(0.4, 0.3, 1.0), variant: str = "auto") -> Path:
    """Render the picture to ``path`` (8-bit sRGB PNG); returns the path."""
    use_variant(variant)
    scene = keypoint_scene(vertices, faces, keypoints, size_px, spp, view)
    rgb = np.asarray(mi.render(scene, seed=0), dtype=float)
    srgb = np.where(rgb <= 0.0031308, 12.92 * rgb, 1.055 * np.clip(rgb, 0, None) ** (1 / 2.4) - 0.055)
    write_png(Path(path), (np.clip(srgb, 0, 1) * 255).round().astype(np.uint8))
    return Path(path)
