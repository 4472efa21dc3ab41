"""Sparse 3D key-feature models of the target (seed 001, section 2.2 and Fig. 2), saved and loaded as CSV or PLY.

- ``manual``: the corners of the hexagon (front and back) and of the octagonal frame (outer
  and inner) and points of the cone (apex and base), from the mock-up's construction.
- ``harris3d``: Harris3D keypoints of the dense mesh with PCL semantics
  (:func:`prlearn.keypoints.harris3d`; the seed used radius 35 mm, threshold 1e-6 on a
  model in millimetres: here 0.035 m, 1e-6, as the response is scale-free).
- ``harris3d_manual``: Harris3D points on the hexagonal body plus a reduced manual set on
  the octagon (its eight outer corners).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from prlearn.errors import require
from prlearn.keypoints import Keypoints, harris3d
from prlearn.pose.target import HEX_HALF_LENGTH, HEX_RADIUS, TargetGeometry

MODELS = ("manual", "harris3d", "harris3d_manual")


#: Seed 001's Harris3D radius on its target (the mock-up's scale); other targets are sized by their own surface.
SEED_HARRIS_RADIUS_M = 0.035


@dataclass(frozen=True)
class KeyFeatureModel:
    """A named set of 3D points [K, 3] in the target frame (metres)."""

    name: str
    points: np.ndarray

    def __post_init__(self) -> None:
        p = np.asarray(self.points, dtype=float)
        require(p.ndim == 2 and p.shape[1] == 3, f"key-feature model {self.name}: points must be [K, 3]")
        require(len(p) >= 4, f"key-feature model {self.name}: needs >= 4 points for PnP, has {len(p)}")
        object.__setattr__(self, "points", p)

    def save(self, path: Path) -> Path:
        """CSV or PLY by suffix (through :class:`prlearn.keypoints.Keypoints`)."""
        n = len(self.points)
        return Keypoints(np.arange(n), self.points, np.zeros(n), np.zeros(n)).save(path)

    @classmethod
    def load(cls, path: Path, name: str | None = None) -> KeyFeatureModel:
        return cls(name or Path(path).stem, Keypoints.load(path).positions)


def manual_model(geometry: TargetGeometry) -> KeyFeatureModel:
    return KeyFeatureModel("manual", np.vstack([geometry.hexagon_corners, geometry.octagon_corners,
                                                geometry.cone_points]))


def harris_model(vertices: np.ndarray, faces: np.ndarray, radius_m: float = SEED_HARRIS_RADIUS_M,
                 threshold: float = 1e-6) -> KeyFeatureModel:
    return KeyFeatureModel("harris3d", harris3d(vertices, faces, radius_m, threshold).positions)


def combined_model(harris: KeyFeatureModel, geometry: TargetGeometry) -> KeyFeatureModel:
    """Harris3D points on the hexagonal body (|z| <= half length, within its circumradius) + 8 octagon corners."""
    p = harris.points
    on_body = (np.abs(p[:, 2]) <= HEX_HALF_LENGTH + 1e-3) & (np.hypot(p[:, 0], p[:, 1]) <= HEX_RADIUS + 1e-3)
    return KeyFeatureModel("harris3d_manual", np.vstack([p[on_body], geometry.octagon_corners[:8]]))


def build_models(names, vertices, faces, geometry: TargetGeometry | None, radius_m: float,
                 threshold: float) -> list[KeyFeatureModel]:
    """The named models; ``manual`` and ``harris3d_manual`` need the mock-up's construction geometry."""
    unknown = sorted(set(names) - set(MODELS))
    require(not unknown, f"models: unknown {unknown}; known: {list(MODELS)} (or a file path)")
    needs_harris = {"harris3d", "harris3d_manual"} & set(names)
    harris = harris_model(vertices, faces, radius_m, threshold) if needs_harris else None
    out = []
    for name in names:
        if name != "harris3d":
            require(geometry is not None, f"models: {name!r} needs the procedural mock-up's construction points")
        out.append({"manual": lambda: manual_model(geometry), "harris3d": lambda: harris,
                    "harris3d_manual": lambda: combined_model(harris, geometry)}[name]())
    return out
