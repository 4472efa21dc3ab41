"""The pose-tracking target: a procedural mock-up like seed 001's (DEOS-like client).

A user's own target is a catalog object (``target.object``, with ``catalog.path`` for a mesh file).

Seed 001, section 2.2: a hexagonal body with an MLI front face and six solar side panels, a
nose cone, and a disc in an octagonal frame; a dense STL (42k vertices). Here, in metres,
in the target frame (origin at the body's centre, z the principal axis, front toward +z):

- hexagonal prism, circumradius 0.55, z in [-0.40, 0.40]: front cap MLI foil, six sides
  solar cells, back cap black paint;
- nose cone at the back: base radius 0.35 at z = -0.40, apex at z = -0.85 (white paint);
- on a short post (radius 0.05, metal) in front: an octagonal frame (circumradii 0.38-0.46,
  z in [0.55, 0.58], metal) around a disc (radius 0.36, white).

Every face is subdivided to edges <= ``max_edge_m`` (default 0.02 m: about 40k vertices).
:class:`TargetGeometry` keeps the construction points a person would pick by hand.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import trimesh

from prlearn.catalog import CatalogObject
from prlearn.catalog.parts import cone, cylinder
from prlearn.errors import require
from prlearn.mesh.operators import surface_radius

HEX_RADIUS, HEX_HALF_LENGTH = 0.55, 0.40
CONE_RADIUS, CONE_APEX_Z = 0.35, -0.85
FRAME_INNER, FRAME_OUTER, FRAME_Z = 0.38, 0.46, (0.55, 0.58)
DISC_RADIUS = 0.36


@dataclass(frozen=True)
class TargetGeometry:
    """Construction points (target frame, metres): hexagon corners [12], octagon corners [16], cone points [7]."""

    hexagon_corners: np.ndarray
    octagon_corners: np.ndarray
    cone_points: np.ndarray


def _ring(radius: float, z: float, sections: int, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * np.pi * np.arange(sections) / sections
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(sections, z)])


def _hexagon_body() -> list[tuple[trimesh.Trimesh, str]]:
    back, front = _ring(HEX_RADIUS, -HEX_HALF_LENGTH, 6), _ring(HEX_RADIUS, HEX_HALF_LENGTH, 6)
    sides = []
    for k in range(6):
        j = (k + 1) % 6
        sides += [[k, j, 6 + j], [k, 6 + j, 6 + k]]
    side_mesh = trimesh.Trimesh(np.vstack([back, front]), sides, process=False)
    fan = [[0, k, k + 1] for k in range(1, 5)]
    front_cap = trimesh.Trimesh(front, fan, process=False)
    back_cap = trimesh.Trimesh(back, [f[::-1] for f in fan], process=False)
    return [(side_mesh, "solar_cell"), (front_cap, "mli_foil"), (back_cap, "black_paint")]


def _octagonal_frame() -> trimesh.Trimesh:
    z0, z1 = FRAME_Z
    rings = [_ring(FRAME_OUTER, z0, 8), _ring(FRAME_OUTER, z1, 8), _ring(FRAME_INNER, z1, 8), _ring(FRAME_INNER, z0, 8)]
    faces = []
    for r in range(4):
        a, b = 8 * r, 8 * ((r + 1) % 4)
        for k in range(8):
            j = (k + 1) % 8
            faces += [[a + k, a + j, b + j], [a + k, b + j, b + k]]
    mesh = trimesh.Trimesh(np.vstack(rings), faces, process=False)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def _subdivide(parts: list[tuple[trimesh.Trimesh, str]], max_edge: float):
    names = tuple(sorted({m for _, m in parts}))
    vertices, faces, material, offset = [], [], [], 0
    for mesh, name in parts:
        v, f = trimesh.remesh.subdivide_to_size(mesh.vertices, mesh.faces, max_edge)
        vertices.append(v)
        faces.append(f + offset)
        material.append(np.full(len(f), names.index(name), dtype=np.int32))
        offset += len(v)
    return np.vstack(vertices), np.vstack(faces), np.concatenate(material), names


def deos_like_target(max_edge_m: float = 0.02) -> tuple[CatalogObject, TargetGeometry]:
    """The procedural mock-up (module docstring) as a renderable object, and its construction points."""
    require(max_edge_m > 0, f"target.max_edge_m: must be > 0, got {max_edge_m}")
    parts = _hexagon_body()
    parts.append((cone(CONE_RADIUS, -CONE_APEX_Z - HEX_HALF_LENGTH, (0, 0, -HEX_HALF_LENGTH), (0, 0, -1),
                       "white_paint", sections=24).mesh, "white_paint"))
    parts.append((cylinder(0.05, (0, 0, HEX_HALF_LENGTH), (0, 0, FRAME_Z[0]), "metal", sections=12).mesh, "metal"))
    parts.append((_octagonal_frame(), "metal"))
    parts.append((cylinder(DISC_RADIUS, (0, 0, FRAME_Z[0] + 0.005), (0, 0, FRAME_Z[1] - 0.005), "dish",
                           sections=32).mesh, "dish"))
    v, f, material, names = _subdivide(parts, max_edge_m)
    mesh = trimesh.Trimesh(v, f, process=False)
    geometry = TargetGeometry(
        hexagon_corners=np.vstack([_ring(HEX_RADIUS, HEX_HALF_LENGTH, 6), _ring(HEX_RADIUS, -HEX_HALF_LENGTH, 6)]),
        octagon_corners=np.vstack([_ring(FRAME_OUTER, FRAME_Z[1], 8), _ring(FRAME_INNER, FRAME_Z[1], 8)]),
        cone_points=np.vstack([[0.0, 0.0, CONE_APEX_Z], _ring(CONE_RADIUS, -HEX_HALF_LENGTH, 6)]),
    )
    return CatalogObject("deos_like", "satellite", 0, mesh, material, names), geometry


def catalog_target(obj: CatalogObject, max_edge_fraction: float = 0.02) -> CatalogObject:
    """A catalog object as the target, its faces subdivided to edges <= ``max_edge_fraction`` x its surface radius.

    Harris3D works on the points of the mesh (PCL semantics): a flat face of a coarse mesh has
    none inside, so the target is made dense first, as the seed's STL was.
    """
    require(max_edge_fraction > 0, f"target.max_edge_fraction: must be > 0, got {max_edge_fraction}")
    max_edge = max_edge_fraction * surface_radius(obj.mesh.vertices, obj.mesh.faces)
    v, f, material, names = _subdivide([(m, name) for name, m in obj.submeshes().items()], max_edge)
    return dataclasses.replace(obj, mesh=trimesh.Trimesh(v, f, process=False), face_material=material,
                               material_names=names)
