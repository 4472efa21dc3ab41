"""Shape from silhouette: sphere carving and a voxel visual hull, with IoU and Chamfer accuracy.

Seed 000, section 2.2. The carving core (:mod:`prlearn.shape.carving`) takes plain masks and
poses; :mod:`prlearn.shape.silhouettes` renders them for catalog objects.
"""

from prlearn.shape.carving import EmptyHull, Views, consistent, sphere_carving, voxel_hull
from prlearn.shape.metrics import chamfer_fraction, volumetric_iou

__all__ = ["EmptyHull", "Views", "consistent", "sphere_carving", "voxel_hull", "volumetric_iou", "chamfer_fraction"]
