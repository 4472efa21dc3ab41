"""Keypoint graphs and their matching: a frame-independent fingerprint of an object (seed 000, section 3.1).

A keypoint graph has the keypoints' positions and scales as vertex values and their
Euclidean distances as edge values, so it does not depend on the object frame. Matching a
measured set against a catalog follows star-tracker and LIDAR-reflector identification:

1. Invariant features. Every triangle of (up to ``max_points``, default 50) keypoints gives its sorted
   side lengths and the scales of its vertices, ordered by the opposite side. These six
   numbers are invariant to rotation and translation.
2. Voting. Tolerances are fractions of each catalog graph's size s (the RMS distance of its
   keypoints from their centroid), because the catalog spans 4 m spacecraft to a 290 km
   asteroid. Each graph has its own KD-tree of triangles in units of s. A measured triangle,
   in metres (the range is known, so sizes are metric), is divided by each graph's s and
   looked up within ``distance_tol`` (and ``scale_tol`` on scales). Each hit votes for that
   graph and proposes three correspondences.
3. Consistency. For the graphs with the most votes, up to ``hypotheses`` proposals are
   turned into a rigid motion (Kabsch fit on the three pairs). The proposal that brings the
   most catalog keypoints within ``distance_tol`` x s of a measured one of the same scale
   (within ``scale_tol`` x s; paired one-to-one,
   by the assignment of least total distance) wins, and its motion is fitted again on all
   its inlier pairs.

The score is that inlier count over min(measured, catalog) size. Below ``min_score``, with
fewer than ``min_inliers`` consistent pairs (three pairs always fit a rigid motion exactly,
so a tiny measured set would otherwise score 1), or with fewer than 3 measured points, the
answer is an explicit "no match". Triangles make
the vote robust to missing and spurious keypoints; the rigid check then rejects the chance
triangle matches that voting alone would count. This is the same two-stage design as
star-tracker lost-in-space algorithms.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

from prlearn.errors import PrlearnError, require
from prlearn.files import atomic_writer
from prlearn.keypoints.dog import DogConfig, detect
from prlearn.keypoints.scale_space import ScaleSpaceConfig


@dataclass(frozen=True)
class KeypointGraph:
    """A named keypoint set: positions [K, 3] and scales [K] in one length unit."""

    name: str
    positions: np.ndarray
    scales: np.ndarray


@dataclass(frozen=True)
class GraphMatch:
    """The answer of :func:`match`: object name (None: no match), score, correspondences and the rigid pose.

    ``pairs`` [M, 2] holds (measured index, catalog index). The pose maps catalog points
    into the measured frame: measured ~ rotation @ catalog + translation.
    """

    name: str | None
    score: float
    pairs: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray


@dataclass(frozen=True)
class MatchConfig:
    """Matcher tolerances (fractions of a catalog graph's size) and budget."""

    distance_tol: float = 0.05
    scale_tol: float = 0.15
    max_points: int = 50
    candidates: int = 3
    hypotheses: int = 300
    min_score: float = 0.65
    min_inliers: int = 6


def _triangles(graph: KeypointGraph, max_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Features [T, 6] and vertex indices [T, 3] (ordered opposite the shortest, middle, longest side)."""
    order = np.arange(len(graph.positions))[:max_points]
    tri = np.array(list(itertools.combinations(order, 3)), dtype=np.int64).reshape(-1, 3)
    p = graph.positions[tri]
    sides = np.stack([np.linalg.norm(p[:, 1] - p[:, 2], axis=1), np.linalg.norm(p[:, 2] - p[:, 0], axis=1),
                      np.linalg.norm(p[:, 0] - p[:, 1], axis=1)], axis=1)  # side k is opposite vertex k
    rank = np.argsort(sides, axis=1, kind="stable")
    tri = np.take_along_axis(tri, rank, axis=1)
    sides = np.take_along_axis(sides, rank, axis=1)
    return np.column_stack([sides, graph.scales[tri]]), tri


def kabsch(source: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R and translation t minimising |R source + t - target|^2 (Kabsch 1976), proper (det R = +1)."""
    cs, ct = source.mean(0), target.mean(0)
    u, _, vt = np.linalg.svd((source - cs).T @ (target - ct))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, ct - r @ cs


def graph_size(graph: KeypointGraph) -> float:
    """RMS distance of the keypoints from their centroid (a length)."""
    p = graph.positions
    return float(np.sqrt(np.mean(np.sum((p - p.mean(0)) ** 2, axis=1))))


class GraphCatalog:
    """Per-graph triangle indices over a catalog of keypoint graphs."""

    def __init__(self, graphs: list[KeypointGraph], config: MatchConfig = MatchConfig()):
        require(len(graphs) > 0, "catalog: no keypoint graphs")
        self.graphs, self.config = graphs, config
        self.sizes, self.vertices, self.trees = [], [], []
        for graph in graphs:
            require(len(graph.positions) >= 3, f"catalog: graph {graph.name!r} has fewer than 3 keypoints")
            size = graph_size(graph)
            require(size > 0, f"catalog: graph {graph.name!r} has all its keypoints at one point")
            features, tri = _triangles(graph, config.max_points)
            self.sizes.append(size)
            self.vertices.append(tri)
            self.trees.append(cKDTree(self._normalise(features, size)))

    def _normalise(self, features: np.ndarray, size: float) -> np.ndarray:
        c = self.config
        return np.column_stack([features[:, :3] / (c.distance_tol * size), features[:, 3:] / (c.scale_tol * size)])

    def _score(self, measured: KeypointGraph, g: int, r: np.ndarray, t: np.ndarray):
        moved = self.graphs[g].positions @ r.T + t
        tol = self.config.distance_tol * self.sizes[g]
        distance = np.linalg.norm(measured.positions[:, None, :] - moved[None, :, :], axis=2)  # [measured, catalog]
        same_scale = np.abs(measured.scales[:, None] - self.graphs[g].scales[None, :]) <= self.config.scale_tol * self.sizes[g]
        close = (distance <= tol) & same_scale
        rows, cols = linear_sum_assignment(np.where(close, distance, 1e3 * tol))  # one-to-one pairs
        keep = close[rows, cols]
        pairs = np.column_stack([rows[keep], cols[keep]])
        return len(pairs) / min(len(measured.positions), len(self.graphs[g].positions)), pairs

    def _refine(self, measured: KeypointGraph, best: GraphMatch) -> GraphMatch:
        """The winning pose fitted again on all its inlier pairs (Kabsch), kept where it scores no lower."""
        if best.name is None or len(best.pairs) < 3:
            return best
        g = next(k for k, graph in enumerate(self.graphs) if graph.name == best.name)
        r, t = kabsch(self.graphs[g].positions[best.pairs[:, 1]], measured.positions[best.pairs[:, 0]])
        score, pairs = self._score(measured, g, r, t)
        return GraphMatch(best.name, score, pairs, r, t) if score >= best.score else best

    def match(self, measured: KeypointGraph) -> GraphMatch:
        """Identify ``measured`` (positions in any frame, metric); an explicit no-match below ``min_score``."""
        none = GraphMatch(None, 0.0, np.zeros((0, 2), dtype=int), np.eye(3), np.zeros(3))
        if len(measured.positions) < 3:
            return none
        features, tri = _triangles(measured, self.config.max_points)
        hits = []
        for g, tree in enumerate(self.trees):
            found = tree.query_ball_point(self._normalise(features, self.sizes[g]), r=1.0)
            query = np.repeat(np.arange(len(found)), [len(h) for h in found])
            hits.append((query, np.concatenate([np.asarray(h, dtype=int) for h in found]) if len(query) else query))
        votes = np.array([len(q) for q, _ in hits])
        best = none
        rng = np.random.default_rng(0)
        for g in np.argsort(-votes)[: self.config.candidates]:
            query, catalog = hits[g]
            for k in rng.permutation(len(query))[: self.config.hypotheses]:
                r, t = kabsch(self.graphs[g].positions[self.vertices[g][catalog[k]]], measured.positions[tri[query[k]]])
                score, pairs = self._score(measured, g, r, t)
                if score > best.score:
                    best = GraphMatch(self.graphs[g].name, score, pairs, r, t)
        best = self._refine(measured, best)
        if best.score < self.config.min_score or len(np.unique(best.pairs[:, 0])) < self.config.min_inliers:
            return GraphMatch(None, best.score, best.pairs, best.rotation, best.translation)
        return best


def graph_from_mesh(name: str, vertices, faces, operator: str = "cotangent", max_points: int = 50,
                    scale_space: ScaleSpaceConfig = ScaleSpaceConfig(), dog: DogConfig = DogConfig()) -> KeypointGraph:
    """The keypoint graph of a mesh: its ``max_points`` strongest DoG keypoints (mean curvature, ``operator``).

    ``scale_space`` and ``dog`` go to :func:`prlearn.keypoints.detect` (the ladder is in object
    units by default, so graphs of two triangulations of one surface share their levels).
    """
    kp = detect(vertices, faces, operator, scale_space=scale_space, dog=dog).strongest(max_points)
    return KeypointGraph(name, kp.positions, kp.scales)


def save_graphs(path, graphs: list[KeypointGraph]):
    """Write a catalog of keypoint graphs to one ``.npz`` (atomically); returns the path."""
    path = Path(path)
    counts = np.array([len(g.positions) for g in graphs])
    with atomic_writer(path) as f:
        np.savez(f, names=np.array([g.name for g in graphs]), counts=counts,
                 positions=np.concatenate([g.positions for g in graphs]), scales=np.concatenate([g.scales for g in graphs]))
    return path


def load_graphs(path) -> list[KeypointGraph]:
    """Read a catalog written by :func:`save_graphs`; a one-line error for anything else."""
    path = Path(path)
    try:
        with np.load(path) as data:
            bounds = np.concatenate([[0], np.cumsum(data["counts"])])
            return [KeypointGraph(str(n), data["positions"][a:b], data["scales"][a:b])
                    for n, a, b in zip(data["names"], bounds[:-1], bounds[1:])]
    except (OSError, KeyError, ValueError) as exc:
        raise PrlearnError(f"{path}: not a keypoint-graph catalog ({exc})") from None
