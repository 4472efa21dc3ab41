"""Centre-of-intensity (COI) bearing bias: closed forms, perspective term, primitives, measurement, correction.

Seed 000, section 4. Modules: :mod:`~prlearn.coi.sphere` (closed forms and derivation),
:mod:`~prlearn.coi.perspective` (finite range), :mod:`~prlearn.coi.primitives` and
:mod:`~prlearn.coi.table` (ellipsoid, box, cylinder), :mod:`~prlearn.coi.measure` (COI of a
blob), :mod:`~prlearn.coi.correction` (corrected centre and bearing). The rendered
validation and the catalog study live in :mod:`~prlearn.coi.validation` and
:mod:`~prlearn.coi.study` (they import Mitsuba and the datasets; this package does not).
"""

from prlearn.coi.correction import angle_between, bearing, correct, corrected_bearing
from prlearn.coi.measure import IntensityCentroid, center_of_intensity
from prlearn.coi.perspective import orthographic_error, perspective_offset
from prlearn.coi.primitives import Box, Cylinder, Ellipsoid, ellipsoid_uniform_offset, primitive_offset
from prlearn.coi.sphere import LAWS, centroid_offset, lunar_lambert, sphere_moments
from prlearn.coi.table import OffsetTable

__all__ = [
    "LAWS", "centroid_offset", "sphere_moments", "lunar_lambert", "perspective_offset", "orthographic_error",
    "center_of_intensity", "IntensityCentroid", "correct", "bearing", "corrected_bearing", "angle_between",
    "Ellipsoid", "Box", "Cylinder", "primitive_offset", "ellipsoid_uniform_offset", "OffsetTable",
]
