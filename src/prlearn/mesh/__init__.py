"""Triangle meshes as plain arrays: cleaning, Laplace-Beltrami operators (one convention), curvature.

``laplacian(vertices, faces, kind)`` returns (L, M) with L positive semi-definite and M the
vertex areas, so that L phi = lambda M phi approximates -Delta phi = lambda phi
(:mod:`prlearn.mesh.operators`).
"""

from prlearn.mesh.clean import CleanReport, clean_mesh
from prlearn.mesh.curvature import gaussian_curvature, mean_curvature, vertex_normals
from prlearn.mesh.operators import KINDS, laplacian, mean_edge_length, surface_centroid, surface_radius

__all__ = ["CleanReport", "clean_mesh", "laplacian", "KINDS", "mean_edge_length", "surface_centroid", "surface_radius",
           "mean_curvature", "gaussian_curvature", "vertex_normals"]
