"""Rotations: the one quaternion convention of prlearn, and uniform sampling of SO(3).

Convention: unit quaternions q = (w, x, y, z), scalar first, Hamilton product, active
rotations. ``quat_to_matrix(q) @ p`` rotates the vector p. A rotation "from frame A to
frame B", R_BA, maps coordinates of a vector in A to its coordinates in B. The manifest's
``q_*`` columns hold R_cam_obj: object-frame coordinates to camera-frame coordinates.
"""

from __future__ import annotations

import numpy as np


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices [..., 3, 3] from unit quaternions [..., 4] (w, x, y, z)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=-2,
    )


def matrix_to_quat(r: np.ndarray) -> np.ndarray:
    """Unit quaternions [..., 4] (w >= 0) from rotation matrices [..., 3, 3].

    Uses the symmetric 4x4 matrix whose dominant eigenvector is the quaternion
    (Bar-Itzhack 2000), which is robust for every rotation angle.
    """
    r = np.asarray(r, dtype=float)
    m = r
    k = np.stack(
        [
            np.stack([m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2], m[..., 2, 1] - m[..., 1, 2],
                      m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1),
            np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
                      m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
            np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0],
                      m[..., 1, 1] - m[..., 0, 0] - m[..., 2, 2], m[..., 1, 2] + m[..., 2, 1]], -1),
            np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0],
                      m[..., 1, 2] + m[..., 2, 1], m[..., 2, 2] - m[..., 0, 0] - m[..., 1, 1]], -1),
        ],
        axis=-2,
    ) / 3.0
    _, vecs = np.linalg.eigh(k)
    q = vecs[..., :, -1]
    return q * np.where(q[..., :1] < 0, -1.0, 1.0)


def random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` rotation matrices drawn uniformly (Haar measure) on SO(3).

    Normalised 4D Gaussian samples are uniform on S^3, hence uniform quaternions
    (Shoemake, "Uniform random rotations", Graphics Gems III, 1992).
    """
    q = rng.standard_normal((n, 4))
    return quat_to_matrix(q / np.linalg.norm(q, axis=1, keepdims=True))


def rotation_about_axis(axis: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """Rotation matrices [..., 3, 3] for a right-handed rotation by ``angle_rad`` about unit ``axis`` [..., 3]."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    half = 0.5 * np.asarray(angle_rad, dtype=float)[..., None]
    q = np.concatenate([np.cos(half), np.sin(half) * axis], axis=-1)
    return quat_to_matrix(q)
