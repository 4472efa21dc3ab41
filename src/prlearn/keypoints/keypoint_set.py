"""A set of mesh keypoints (vertex indices, positions, scales as lengths, responses) and its files.

Files: CSV (``index,x,y,z,scale,response,level``, one keypoint per row) or ASCII PLY
(vertex elements with the same properties), written atomically; either loads back.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from prlearn.errors import PrlearnError, require
from prlearn.files import atomic_write_text

COLUMNS = ("index", "x", "y", "z", "scale", "response", "level")


@dataclass(frozen=True)
class Keypoints:
    """Keypoints of one mesh: vertex ``indices`` [K], ``positions`` [K, 3], ``scales`` [K] (lengths), ``responses`` [K].

    ``levels`` [K] is the scale-space level of a DoG keypoint (-1 for single-scale detectors).
    """

    indices: np.ndarray
    positions: np.ndarray
    scales: np.ndarray
    responses: np.ndarray
    levels: np.ndarray = field(default=None)

    def __post_init__(self) -> None:
        if self.levels is None:
            object.__setattr__(self, "levels", np.full(len(self.indices), -1, dtype=np.int64))

    def __len__(self) -> int:
        return len(self.indices)

    def strongest(self, count: int) -> Keypoints:
        """The ``count`` keypoints of largest |response|, in their original order."""
        keep = np.sort(np.argsort(-np.abs(self.responses), kind="stable")[:count])
        return Keypoints(self.indices[keep], self.positions[keep], self.scales[keep], self.responses[keep],
                         self.levels[keep])

    def table(self) -> np.ndarray:
        return np.column_stack([self.indices, self.positions, self.scales, self.responses, self.levels])

    def save(self, path: Path) -> Path:
        """Write CSV or PLY by the file's suffix."""
        path = Path(path)
        require(path.suffix in (".csv", ".ply"), f"{path}: keypoints are saved as .csv or .ply")
        buf = io.StringIO()
        if path.suffix == ".ply":
            buf.write(f"ply\nformat ascii 1.0\nelement vertex {len(self)}\n")
            buf.write("property int index\nproperty float x\nproperty float y\nproperty float z\n"
                      "property float scale\nproperty float response\nproperty int level\nend_header\n")
        else:
            buf.write(",".join(COLUMNS) + "\n")
        sep = " " if path.suffix == ".ply" else ","
        for row in self.table():
            buf.write(sep.join([str(int(row[0]))] + [repr(float(x)) for x in row[1:6]] + [str(int(row[6]))]) + "\n")
        atomic_write_text(path, buf.getvalue())
        return path

    @classmethod
    def load(cls, path: Path) -> Keypoints:
        path = Path(path)
        require(path.is_file(), f"{path}: no such keypoint file")
        try:
            lines = path.read_text().splitlines()
            if path.suffix == ".ply":
                body = lines[lines.index("end_header") + 1:]
                data = np.array([[float(x) for x in line.split()] for line in body if line.strip()])
            else:
                require(lines[0].split(",") == list(COLUMNS), f"{path}: header must be {','.join(COLUMNS)}")
                data = np.array([[float(x) for x in line.split(",")] for line in lines[1:] if line.strip()])
        except (ValueError, IndexError) as exc:
            raise PrlearnError(f"{path}: not a keypoint file ({exc})") from None
        data = data.reshape(-1, len(COLUMNS))
        return cls(data[:, 0].astype(np.int64), data[:, 1:4], data[:, 4], data[:, 5], data[:, 6].astype(np.int64))
