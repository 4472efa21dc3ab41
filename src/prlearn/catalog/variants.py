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

Appendages. Before the stretch, a variant may also change an object's booms, antennas and
struts: the connected parts of its mesh that are thin (second-largest principal extent at most
``THIN_FRACTION`` of the bounding diameter) and long (largest extent at least ``THIN_ASPECT``
times that). Each one's cross-section is scaled about its long axis by a factor drawn
log-uniformly from [1, ``appendage_width``], and each one longer than ``STOWED_MIN_FRACTION`` of
the bounding diameter is left out (stowed, as deployables are before deployment, or absent from
a model) with probability ``appendage_stowed``. Models of one spacecraft differ there: a
printable model thickens its booms to a printable width or leaves them out, and at partially
resolved scale a boom 0.1 m or 0.5 m wide is the difference between invisible and a bright line
(measured in docs/meshes.md, "Appendages in the family").

A variant must stay its own class's: among the catalog's objects, the nearest to it in D2
shape distance (``prlearn.catalog.descriptor``) is the object it was made from. A draw that
is nearer another object (a stretched Vesta that looks like Ryugu) is drawn again, up to
``MAX_ATTEMPTS`` times.
"""

from __future__ import annotations

import dataclasses
import zlib
from dataclasses import dataclass

import numpy as np
import trimesh

from prlearn.catalog.descriptor import d2_descriptor, l1_distances
from prlearn.catalog.objects import CatalogObject
from prlearn.errors import PrlearnError, require

#: Plane waves in the smooth displacement field of a variant.
WAVES = 6
#: Last entropy word of a variant's Generator: keeps variant draws apart from every other seed.
VARIANT_WORD = 0x5641_5249  # "VARI"
#: Last entropy word of a variant's appendage draws (kept apart from its stretch and warp draws).
APPENDAGE_WORD = 0x4150_5044  # "APPD"
#: Draws of one variant before its class is declared too close to another for these settings.
MAX_ATTEMPTS = 20
#: An appendage is at most this fraction of the bounding diameter across ...
THIN_FRACTION = 0.03
#: ... and at least this many times longer than it is wide.
THIN_ASPECT = 6.0
#: Appendages at least this fraction of the bounding diameter long may be stowed (left out).
STOWED_MIN_FRACTION = 0.2


@dataclass(frozen=True)
class Appendage:
    """A thin, long connected part of a mesh: its vertex indices, centroid, unit long axis (object frame),
    length and width (metres)."""

    vertices: np.ndarray
    centre: np.ndarray
    axis: np.ndarray
    length_m: float
    width_m: float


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


def appendages(mesh: trimesh.Trimesh) -> list[Appendage]:
    """The booms, antennas and struts of ``mesh`` (module docstring: thin, long connected parts), in label order."""
    faces = np.asarray(mesh.faces)
    labels = trimesh.graph.connected_component_labels(mesh.face_adjacency, node_count=len(faces))
    vertices = np.asarray(mesh.vertices, dtype=float)
    diameter = 2.0 * float(np.linalg.norm(vertices, axis=1).max())
    out = []
    for label in range(int(labels.max()) + 1 if len(labels) else 0):
        index = np.unique(faces[labels == label])
        points = vertices[index]
        centre = points.mean(axis=0)
        axes = principal_axes(points - centre)  # ascending: the last column is the long axis
        width, length = np.ptp((points - centre) @ axes, axis=0)[1:]
        if width <= THIN_FRACTION * diameter and length >= THIN_ASPECT * width:
            out.append(Appendage(index, centre, axes[:, 2], float(length), float(width)))
    return out


def vary_appendages(obj: CatalogObject, width: float, stowed: float, rng: np.random.Generator) -> CatalogObject:
    """``obj`` with each appendage widened by a factor log-uniform in [1, ``width``] and each long one left out
    with probability ``stowed`` (module docstring); two draws per appendage, in :func:`appendages` order."""
    vertices = np.array(obj.mesh.vertices, dtype=float)
    diameter = 2.0 * obj.bounding_radius_m
    left_out = np.zeros(len(vertices), dtype=bool)
    for part in appendages(obj.mesh):
        factor, stow = np.exp(rng.uniform(0.0, np.log(width))), rng.random() < stowed
        if stow and part.length_m >= STOWED_MIN_FRACTION * diameter:
            left_out[part.vertices] = True
            continue
        offset = vertices[part.vertices] - part.centre
        along = np.outer(offset @ part.axis, part.axis)
        vertices[part.vertices] = part.centre + along + factor * (offset - along)
    keep = ~left_out[np.asarray(obj.mesh.faces)].any(axis=1)
    mesh = trimesh.Trimesh(vertices, np.asarray(obj.mesh.faces)[keep], process=False)
    mesh.remove_unreferenced_vertices()
    return dataclasses.replace(obj, mesh=mesh, face_material=np.asarray(obj.face_material)[keep])


def _centre(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    centre = mesh.center_mass if mesh.is_volume else mesh.triangles_center.T @ mesh.area_faces / mesh.area
    return trimesh.Trimesh(mesh.vertices - centre, mesh.faces, process=False)


def shape_variant(obj: CatalogObject, index: int, stretch: float, warp: float, seed: int = 0,
                  attempt: int = 0, appendage_width: float = 1.0, appendage_stowed: float = 0.0) -> CatalogObject:
    """Draw ``attempt`` of variant ``index`` of ``obj`` (module docstring); index 0 is ``obj``. Its Generators are
    ``default_rng([seed, crc32(name), index, attempt, WORD])`` with WORD ``APPENDAGE_WORD`` for the appendages
    (only when ``appendage_width`` > 1 or ``appendage_stowed`` > 0) and ``VARIANT_WORD`` for the stretch and
    warp: the same in every process."""
    require(index >= 0, f"shape variant index: must be >= 0, got {index}")
    if index == 0:
        return obj
    words = [seed, zlib.crc32(obj.name.encode()), index, attempt]
    if appendage_width > 1.0 or appendage_stowed > 0.0:
        obj = vary_appendages(obj, appendage_width, appendage_stowed, np.random.default_rng([*words, APPENDAGE_WORD]))
    rng = np.random.default_rng([*words, VARIANT_WORD])
    v = np.asarray(obj.mesh.vertices, dtype=float)
    q = principal_axes(v)
    stretched = v @ (q * rng.uniform(1.0 - stretch, 1.0 + stretch, 3)) @ q.T
    radius = obj.bounding_radius_m
    moved = stretched + warp * radius * smooth_field(v / radius, rng)
    return dataclasses.replace(obj, mesh=_centre(trimesh.Trimesh(moved, obj.mesh.faces, process=False)))


def class_variants(objects: list[CatalogObject], count: int, stretch: float, warp: float, seed: int = 0,
                   appendage_width: float = 1.0, appendage_stowed: float = 0.0) -> dict[str, list[CatalogObject]]:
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
                variant = shape_variant(obj, k, stretch, warp, seed, attempt, appendage_width, appendage_stowed)
                if l1_distances(d2_descriptor(variant.mesh)[None], reference)[0].argmin() == own:
                    out[obj.name].append(variant)
                    break
            else:
                raise PrlearnError(f"stream.shape_variants: no draw of variant {k} of {obj.name} in {MAX_ATTEMPTS} "
                                   f"stays nearer {obj.name} than every other object; lower stream.shape_stretch "
                                   f"({stretch}), stream.shape_warp ({warp}), stream.shape_appendage_width "
                                   f"({appendage_width}) or stream.shape_appendage_stowed ({appendage_stowed})")
    return out
