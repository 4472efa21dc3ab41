"""Shape variants of a catalog object, for training on a family of shapes per class (domain randomisation).

A real object differs from its procedural namesake in proportions and outline (docs/meshes.md,
"The gap to the real objects"); a recogniser trained on one mesh per class learns that mesh.
Variant k of an object is its mesh under a smooth, seeded deformation, object frame, metres:

    x' = A x + w R u(x / R),    A = Q diag(s) Q^T,

with Q the principal axes of the vertices (eigenvectors of their second-moment matrix), s
three stretches drawn uniformly from [1 - stretch, 1 + stretch], R the bounding radius and u a
smooth random vector field of zero mean and unit RMS over the vertices (a sum of ``WAVES`` plane waves
sin(f n . p + phi) along random unit vectors, f in [1, 3]: a few bumps across the object, so
outlines bend without facets tearing). Then the origin is moved to the new centre of mass
(of the volume for a watertight mesh, else of the surface). Faces, materials and sidedness
are kept: a variant renders like its object. Variant 0 is the object itself.

A variant must stay its own class's: among the catalog's objects, the nearest to it in D2
shape distance (``prlearn.catalog.descriptor``) is the object it was made from. A draw that
is nearer another object (a stretched Vesta that looks like Ryugu) is drawn again, up to
``MAX_ATTEMPTS`` times.
"""

from __future__ import annotations

import dataclasses
import zlib

import numpy as np
import trimesh

from prlearn.catalog.descriptor import d2_descriptor, l1_distances
from prlearn.catalog.objects import CatalogObject
from prlearn.errors import PrlearnError, require

#: Plane waves in the smooth displacement field of a variant.
WAVES = 6
#: Last entropy word of a variant's Generator: keeps variant draws apart from every other seed.
VARIANT_WORD = 0x5641_5249  # "VARI"
#: Draws of one variant before its class is declared too close to another for these settings.
MAX_ATTEMPTS = 20


def principal_axes(vertices: np.ndarray) -> np.ndarray:
    """Columns: the unit eigenvectors of the vertices' second-moment matrix about the origin [3, 3]."""
    return np.linalg.eigh(vertices.T @ vertices / len(vertices))[1]


def smooth_field(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A smooth random vector field [N, 3] at ``points`` [N, 3] (about the unit ball): zero mean, unit RMS over them."""
    directions = rng.standard_normal((WAVES, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    amplitudes = rng.standard_normal((WAVES, 3))
    frequency, phase = rng.uniform(1.0, 3.0, WAVES), rng.uniform(0.0, 2 * np.pi, WAVES)
    field = np.sin(frequency * (points @ directions.T) + phase) @ amplitudes  # [N, 3]
    field -= field.mean(axis=0)  # a translation is no change of shape
    return field / (np.sqrt((field**2).sum(axis=1).mean()) + 1e-12)


def _centre(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    centre = mesh.center_mass if mesh.is_volume else mesh.triangles_center.T @ mesh.area_faces / mesh.area
    return trimesh.Trimesh(mesh.vertices - centre, mesh.faces, process=False)


def shape_variant(obj: CatalogObject, index: int, stretch: float, warp: float, seed: int = 0,
                  attempt: int = 0) -> CatalogObject:
    """Draw ``attempt`` of variant ``index`` of ``obj`` (module docstring); index 0 is ``obj``. Its Generator is
    ``default_rng([seed, crc32(name), index, attempt, VARIANT_WORD])``: the same in every process."""
    require(index >= 0, f"shape variant index: must be >= 0, got {index}")
    if index == 0:
        return obj
    rng = np.random.default_rng([seed, zlib.crc32(obj.name.encode()), index, attempt, VARIANT_WORD])
    v = np.asarray(obj.mesh.vertices, dtype=float)
    q = principal_axes(v)
    stretched = v @ (q * rng.uniform(1.0 - stretch, 1.0 + stretch, 3)) @ q.T
    radius = obj.bounding_radius_m
    moved = stretched + warp * radius * smooth_field(v / radius, rng)
    return dataclasses.replace(obj, mesh=_centre(trimesh.Trimesh(moved, obj.mesh.faces, process=False)))


def class_variants(objects: list[CatalogObject], count: int, stretch: float, warp: float,
                   seed: int = 0) -> dict[str, list[CatalogObject]]:
    """Variants 0 .. count - 1 of every object, each nearest (D2) to its own object among ``objects``
    (module docstring); a one-line error names an object none of whose draws stays its own."""
    require(count >= 1, f"stream.shape_variants: must be >= 1, got {count}")
    if count == 1:
        return {obj.name: [obj] for obj in objects}
    reference = np.stack([d2_descriptor(o.mesh) for o in objects])
    out = {}
    for own, obj in enumerate(objects):
        out[obj.name] = [obj]
        for k in range(1, count):
            for attempt in range(MAX_ATTEMPTS):
                variant = shape_variant(obj, k, stretch, warp, seed, attempt)
                if l1_distances(d2_descriptor(variant.mesh)[None], reference)[0].argmin() == own:
                    out[obj.name].append(variant)
                    break
            else:
                raise PrlearnError(f"stream.shape_variants: no draw of variant {k} of {obj.name} in {MAX_ATTEMPTS} "
                                   f"stays nearer {obj.name} than every other object; lower stream.shape_stretch "
                                   f"({stretch}) or stream.shape_warp ({warp})")
    return out
