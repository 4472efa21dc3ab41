"""Mitsuba scenes of one catalog object in its own frame (metres, origin at the centre of mass).

The batched renderer only needs the shapes and their BSDFs (it lights the scene itself);
the reference path (one ``mi.render`` per view) adds a camera, a directional sun and the
``direct`` integrator. Flat shading: no vertex normals, so facets render as modelled.
"""

from __future__ import annotations

import mitsuba as mi
import numpy as np

from prlearn.catalog import CatalogObject
from prlearn.geometry.camera import PinholeCamera
from prlearn.render.materials import bsdf_dict

#: OpenCV camera axes (x right, y down, z forward) expressed in Mitsuba's camera axes
#: (x left, y up, z forward): a half turn about z.
OPENCV_TO_MITSUBA = np.diag([-1.0, -1.0, 1.0])


def mitsuba_mesh(name: str, vertices: np.ndarray, faces: np.ndarray, material: str,
                 two_sided: bool = False) -> mi.Mesh:
    """A Mitsuba mesh from vertex [V, 3] and face [F, 3] arrays, with the BSDF of ``material``.

    Mitsuba's BSDFs reflect on the side the face normal points to; ``two_sided`` wraps the
    BSDF in ``twosided``, for an open surface whose outside is not known.
    """
    props = mi.Properties()
    bsdf = bsdf_dict(material)
    props["bsdf"] = mi.load_dict({"type": "twosided", "bsdf": bsdf} if two_sided else bsdf)
    mesh = mi.Mesh(name, len(vertices), len(faces), props=props, has_vertex_normals=False,
                   has_vertex_texcoords=False)
    params = mi.traverse(mesh)
    # The buffers' own types: dynamic arrays on every variant (mi.Float is a plain float on scalar ones).
    params["vertex_positions"] = type(params["vertex_positions"])(np.ascontiguousarray(vertices, np.float32).ravel())
    params["faces"] = type(params["faces"])(np.ascontiguousarray(faces, np.uint32).ravel())
    params.update()
    return mesh


def object_shapes(obj: CatalogObject, coverage: bool = False) -> dict:
    """Scene-dict entries, one Mitsuba mesh per material of ``obj`` (all ``black`` for ``coverage``)."""
    return {f"{obj.name}_{material}": mitsuba_mesh(f"{obj.name}_{material}", m.vertices, m.faces,
                                                   "black" if coverage else material, obj.two_sided)
            for material, m in obj.submeshes().items()}


def object_scene(obj: CatalogObject) -> mi.Scene:
    """The object alone, for the batched renderer (no emitter, no sensor)."""
    return mi.load_dict({"type": "scene", **object_shapes(obj)})


def camera_to_world(r_cam_obj: np.ndarray, pos_cam: np.ndarray) -> np.ndarray:
    """4x4 pose of an OpenCV camera in the object frame, from R_cam_obj and the object origin in the camera frame."""
    t = np.eye(4)
    t[:3, :3] = r_cam_obj.T
    t[:3, 3] = -r_cam_obj.T @ pos_cam
    return t


def reference_scene(obj: CatalogObject, camera: PinholeCamera, spp: int, coverage: bool = False) -> mi.Scene:
    """The object with a Mitsuba perspective sensor (same intrinsics as ``camera``), a sun and ``direct``.

    Views are set with :func:`set_reference_view`. The box reconstruction filter keeps the
    LLVM variant bit-reproducible (Gaussian splatting uses atomic adds). With ``coverage``
    the object is black before a uniform unit background, so the image is one minus its
    per-pixel coverage (either side of a face occludes, unlike a one-sided area emitter).
    """
    background = {"background": {"type": "constant", "radiance": 1.0}} if coverage else {}
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective",
            "fov_axis": "x",
            "fov": float(np.degrees(camera.fov_x_rad)),
            "near_clip": 1e-3,
            "far_clip": 1e9,
            "sampler": {"type": "independent", "sample_count": spp},
            "film": {"type": "hdrfilm", "width": camera.width, "height": camera.height,
                     "rfilter": {"type": "box"}, "pixel_format": "rgb"},
        },
        "sun": {"type": "directional", "direction": [0.0, 0.0, -1.0], "irradiance": 1.0},
        **background,
        **object_shapes(obj, coverage),
    })


def set_reference_view(scene: mi.Scene, r_cam_obj: np.ndarray, pos_cam: np.ndarray,
                       sun_cam: np.ndarray) -> None:
    """Point the reference scene's sensor and sun for one view (all vectors in the camera frame)."""
    params = mi.traverse(scene)
    pose = camera_to_world(r_cam_obj, pos_cam)
    pose[:3, :3] = pose[:3, :3] @ OPENCV_TO_MITSUBA
    params["sensor.to_world"] = mi.ScalarTransform4f(pose)
    sun_obj = r_cam_obj.T @ sun_cam  # toward the sun; the light travels the other way
    params["sun.to_world"] = mi.ScalarTransform4f().look_at(origin=[0, 0, 0], target=list(-sun_obj),
                                                               up=_any_perpendicular(sun_obj))
    params.update()


def _any_perpendicular(v: np.ndarray) -> list[float]:
    helper = np.array([1.0, 0.0, 0.0]) if abs(v[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    p = np.cross(v, helper)
    return list(p / np.linalg.norm(p))
