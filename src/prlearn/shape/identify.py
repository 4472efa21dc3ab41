"""The identity of a reconstructed shape from its D2 shape distribution: the nearest catalog object, or none.

Seed 000, section 2.2, recognises an object from the shape its silhouettes carve. Keypoint
graphs (:mod:`prlearn.keypoints.graphs`) need the bulges and tips of the surface, which a
visual hull at a few tens of pixels does not keep (a pixel at 48 px is 4 % of the radius).
The D2 distribution (Osada et al. 2002, "Shape distributions", ACM TOG 21(4);
:func:`prlearn.catalog.descriptor.d2_descriptor`) is a global statistic of the surface: the
histogram of distances between random surface point pairs over the bounding radius, and the
principal axis ratios. A hull that keeps the volume (IoU 0.95-0.98 on the asteroids at
30 views) keeps it too. The descriptor is pose-free and scale-free; it is computed in the
frame the hull is carved in (origin at the centre of mass, as the silhouette poses give it).

The answer is the catalog object whose descriptor is nearest in L1 distance, when that
distance is at most ``max_distance``; beyond it, no match (a shape the catalog does not hold,
or a hull too damaged to tell).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from prlearn.catalog.descriptor import d2_descriptor, l1_distances
from prlearn.errors import require

#: Largest D2 distance accepted as a match: set on 30-view carvings of the 14 catalog objects from silhouette
#: seed 0 (both carvings, 16-48 px), midway between the farthest right asteroid answer and the nearest wrong
#: answer; measured on other seeds and on real shape models in docs/shape.md.
MAX_DISTANCE = 0.18


@dataclass(frozen=True)
class ShapeMatch:
    """The answer of :meth:`ShapeCatalog.identify`: object name (None: no match), its D2 distance and the margin
    to the second nearest object (both L1 distances of descriptors)."""

    name: str | None
    distance: float
    margin: float


class ShapeCatalog:
    """D2 descriptors of named reference meshes (any units; each in its centre-of-mass frame)."""

    def __init__(self, names: list[str], meshes: list[trimesh.Trimesh], max_distance: float = MAX_DISTANCE):
        require(len(names) == len(meshes) >= 2, "shape catalog: need at least two named meshes")
        require(max_distance > 0, f"max_distance: must be > 0, got {max_distance}")
        self.names, self.max_distance = list(names), float(max_distance)
        self.descriptors = np.stack([d2_descriptor(m) for m in meshes])

    def distances(self, mesh: trimesh.Trimesh) -> np.ndarray:
        """D2 distance [len(names)] from ``mesh`` to each catalog mesh, in the order of ``names``."""
        require(len(mesh.faces) > 0, "identify: the mesh has no faces")
        return l1_distances(d2_descriptor(mesh)[None], self.descriptors)[0]

    def identify(self, mesh: trimesh.Trimesh) -> ShapeMatch:
        """The nearest catalog object to ``mesh`` by D2 distance, or no match beyond ``max_distance``."""
        distances = self.distances(mesh)
        first, second = np.argsort(distances)[:2]
        best = float(distances[first])
        name = self.names[first] if best <= self.max_distance else None
        return ShapeMatch(name, best, float(distances[second]) - best)
