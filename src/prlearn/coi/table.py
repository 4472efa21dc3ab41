"""Tabulated COI offsets of a primitive over phase angle and attitude, interpolated at run time.

No closed form exists for most primitive/law pairs (:mod:`prlearn.coi.primitives`), so the
offset vector (sun frame, length units) is tabulated on a phase grid x a set of Haar-
uniform attitudes and interpolated: linearly in phase, and over attitude by inverse-
square-distance weights of the ``k`` nearest tabulated attitudes (geodesic distance on
SO(3), 2 acos |q·q_i|, minimised over the primitive's symmetry rotations, which multiplies
the table's effective density by their number). The attitude-averaged curve (and its spread) is what a filter
uses when the attitude is unknown. Tables are saved as ``.npz`` (atomically).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from prlearn.coi.primitives import Primitive, cast, samples_offsets
from prlearn.coi.sphere import Law, check_phase, law_weights
from prlearn.errors import PrlearnError, require
from prlearn.files import atomic_writer
from prlearn.geometry.rotations import matrix_to_quat, random_rotations, rotation_about_axis


@dataclass(frozen=True)
class OffsetTable:
    """Offsets [K, P, 2] (sun frame, length units) at attitudes [K, 4] (w x y z) and phases [P] (radians)."""

    primitive: str
    law: dict
    phases_rad: np.ndarray
    quaternions: np.ndarray
    offsets: np.ndarray
    symmetry: np.ndarray  # [S, 3, 3] object-frame rotations mapping the shape onto itself

    @classmethod
    def build(cls, primitive: Primitive, law: Law, phases_rad, n_attitudes: int = 512, seed: int = 0,
              resolution: int = 128, progress: bool = False) -> OffsetTable:
        """Ray-cast ``n_attitudes`` Haar-random attitudes (seeded) at every phase of ``phases_rad``."""
        weights = law_weights(law)
        phases = np.sort(np.atleast_1d(check_phase(phases_rad)))
        require(len(phases) >= 2, "phases_rad: a table needs at least two phase angles")
        rotations = random_rotations(np.random.default_rng(seed), n_attitudes)
        offsets = np.stack([samples_offsets(cast(primitive, r, resolution), phases, weights, strict=False)
                            for r in tqdm(rotations, desc=f"COI table {primitive}", disable=not progress)])
        return cls(repr(primitive), weights, phases, matrix_to_quat(rotations), offsets, primitive.symmetry)

    def lookup(self, phase_rad: float, r_cam_obj: np.ndarray, k: int = 4) -> np.ndarray:
        """Interpolated offset [2] (sun frame) at one phase angle and attitude (object -> sun frame)."""
        g = float(check_phase(phase_rad))
        require(self.phases_rad[0] <= g <= self.phases_rad[-1],
                f"phase_rad: {np.degrees(g):.4g} deg is outside the table's "
                f"[{np.degrees(self.phases_rad[0]):.4g}, {np.degrees(self.phases_rad[-1]):.4g}] deg")
        equivalent = matrix_to_quat(np.asarray(r_cam_obj, dtype=float) @ self.symmetry)
        distance = 2 * np.arccos(np.clip(np.abs(self.quaternions @ equivalent.T).max(axis=1), 0.0, 1.0))
        nearest = np.argsort(distance)[:k]
        per_attitude = np.stack([[np.interp(g, self.phases_rad, self.offsets[i, :, c]) for c in range(2)]
                                 for i in nearest])
        weight = 1.0 / (distance[nearest] + 1e-9) ** 2
        usable = np.all(np.isfinite(per_attitude), axis=1)
        if not usable.any():
            raise PrlearnError(f"phase_rad: nothing lit is visible near this attitude at {np.degrees(g):.4g} deg")
        return (weight[usable] @ per_attitude[usable]) / weight[usable].sum()

    def lookup_in_image(self, phase_rad: float, r_cam_obj: np.ndarray, sun_uv, k: int = 4) -> np.ndarray:
        """Offset [2] in image (u, v) axes for a camera-frame attitude and the sun's image direction ``sun_uv``."""
        sun = np.asarray(sun_uv, dtype=float)
        require(np.linalg.norm(sun) > 1e-12, "sun_uv: zero-length sun direction in the image")
        theta = float(np.arctan2(sun[1], sun[0]))
        to_sun_frame = rotation_about_axis(np.array([0.0, 0.0, 1.0]), -theta)
        offset = self.lookup(phase_rad, to_sun_frame @ np.asarray(r_cam_obj, dtype=float), k)
        c, s = np.cos(theta), np.sin(theta)
        return np.array([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1]])

    def attitude_statistics(self) -> dict[str, np.ndarray]:
        """Over attitude, per phase: mean along-sun and cross-sun offset, and the 10th/90th along-sun percentiles."""
        along, across = self.offsets[..., 0], self.offsets[..., 1]
        return {"mean_along": np.nanmean(along, axis=0), "mean_across": np.nanmean(across, axis=0),
                "p10_along": np.nanpercentile(along, 10, axis=0), "p90_along": np.nanpercentile(along, 90, axis=0),
                "dark_fraction": np.mean(np.isnan(along), axis=0)}

    def save(self, path: Path) -> Path:
        path = Path(path)
        with atomic_writer(path) as f:
            np.savez(f, phases_rad=self.phases_rad, quaternions=self.quaternions, offsets=self.offsets,
                     symmetry=self.symmetry,
                     meta=json.dumps({"primitive": self.primitive, "law": self.law}))
        return path

    @classmethod
    def load(cls, path: Path) -> OffsetTable:
        path = Path(path)
        try:
            with np.load(path) as data:
                meta = json.loads(str(data["meta"]))
                return cls(meta["primitive"], meta["law"], data["phases_rad"], data["quaternions"], data["offsets"],
                           data["symmetry"])
        except (OSError, KeyError, ValueError) as exc:
            raise PrlearnError(f"{path}: not a COI offset table ({exc})") from None
