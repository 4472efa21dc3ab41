"""Camera model, rotations and SO(3) sampling, phase-angle geometry and bins."""

from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import (
    SEED_BINS,
    PhaseBin,
    bin_for_phase,
    phase_angle,
    projected_sun_direction,
    sun_direction_at_phase,
)
from prlearn.geometry.rotations import (
    matrix_to_quat,
    quat_to_matrix,
    random_rotations,
    rotation_about_axis,
)

__all__ = [
    "PinholeCamera",
    "PhaseBin",
    "SEED_BINS",
    "bin_for_phase",
    "phase_angle",
    "projected_sun_direction",
    "sun_direction_at_phase",
    "quat_to_matrix",
    "matrix_to_quat",
    "random_rotations",
    "rotation_about_axis",
]
