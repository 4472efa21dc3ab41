"""Keypoints on meshes: LBO scale space and DoG extrema, Harris3D (PCL and Sipiran-Bustos), repeatability.

Plain arrays in (vertices [V, 3], faces [F, 3]); :class:`Keypoints` out, with ``indices``,
``positions``, ``scales`` (lengths, the mesh's unit) and ``responses``.
"""

from prlearn.keypoints.dog import DogConfig, detect, dog_extrema
from prlearn.keypoints.harris import harris3d, harris3d_mesh
from prlearn.keypoints.keypoint_set import Keypoints
from prlearn.keypoints.scale_space import ScaleSpace, ScaleSpaceConfig, build_scale_space

__all__ = ["Keypoints", "detect", "dog_extrema", "DogConfig", "ScaleSpace", "ScaleSpaceConfig", "build_scale_space",
           "harris3d", "harris3d_mesh"]
