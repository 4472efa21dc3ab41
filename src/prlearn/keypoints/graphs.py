"""Keypoint graphs and their matching: a frame-independent fingerprint of an object (seed 000, section 3.1).

A keypoint graph has the keypoints' positions and scales as vertex values and their
Euclidean distances as edge values, so it does not depend on the object frame. Matching a
measured set against a catalog follows star-tracker and LIDAR-reflector identification:

1. Invariant features. Every triangle of (up to ``max_points``) keypoints gives its sorted
   side lengths and the scales of its vertices, ordered by the opposite side. These six
   numbers are invariant to rotation and translation.
2. Voting. Each measured triangle looks up the catalog triangles within ``distance_tol``
   (and ``scale_tol`` on scales) with a KD-tree. Each hit votes for its object and proposes
   three correspondences.
3. Consistency. For the objects with the most votes, up to ``hypotheses`` proposals are
   turned into a rigid motion (Kabsch fit on the three pairs). The proposal that brings the
   most catalog keypoints within ``distance_tol`` of a measured one wins.

The score is that inlier count over min(measured, catalog) size. Below ``min_score`` (or
with fewer than 3 measured points) the answer is an explicit "no match". Triangles make
the vote robust to missing and spurious keypoints; the rigid check then rejects the chance
triangle matches that voting alone would count. This is the same two-stage design as
star-tracker lost-in-space algorithms.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from prlearn.errors import require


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
    """Matcher tolerances (lengths in the graphs' unit) and budget."""

    distance_tol: float = 0.05
    scale_tol: float = 0.5
    max_points: int = 30
    candidates: int = 3
    hypotheses: int = 300
    min_score: float = 0.3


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


class GraphCatalog:
    """Triangle index over a catalog of keypoint graphs."""

    def __init__(self, graphs: list[KeypointGraph], config: MatchConfig = MatchConfig()):
        require(len(graphs) > 0, "catalog: no keypoint graphs")
        self.graphs, self.config = graphs, config
        features, self.owner, self.vertices = [], [], []
        for g, graph in enumerate(graphs):
            require(len(graph.positions) >= 3, f"catalog: graph {graph.name!r} has fewer than 3 keypoints")
            f, tri = _triangles(graph, config.max_points)
            features.append(f)
            self.vertices.append(tri)
            self.owner.append(np.full(len(f), g))
        self.owner, self.vertices = np.concatenate(self.owner), np.concatenate(self.vertices)
        self.tree = cKDTree(self._normalise(np.concatenate(features)))

    def _normalise(self, features: np.ndarray) -> np.ndarray:
        c = self.config
        return np.column_stack([features[:, :3] / c.distance_tol, features[:, 3:] / c.scale_tol])

    def _score(self, measured: KeypointGraph, graph: KeypointGraph, r: np.ndarray, t: np.ndarray):
        moved = graph.positions @ r.T + t
        distance, nearest = cKDTree(measured.positions).query(moved)
        inlier = distance <= self.config.distance_tol
        pairs = np.column_stack([nearest[inlier], np.flatnonzero(inlier)])
        return len(np.unique(pairs[:, 0])) / min(len(measured.positions), len(graph.positions)), pairs

    def match(self, measured: KeypointGraph) -> GraphMatch:
        """Identify ``measured`` (positions in any frame); an explicit no-match below ``min_score``."""
        none = GraphMatch(None, 0.0, np.zeros((0, 2), dtype=int), np.eye(3), np.zeros(3))
        if len(measured.positions) < 3:
            return none
        features, tri = _triangles(measured, self.config.max_points)
        hits = self.tree.query_ball_point(self._normalise(features), r=1.0)
        query = np.repeat(np.arange(len(hits)), [len(h) for h in hits])
        catalog = np.concatenate([np.asarray(h, dtype=int) for h in hits]) if len(query) else np.zeros(0, int)
        if not len(catalog):
            return none
        votes = np.bincount(self.owner[catalog], minlength=len(self.graphs))
        best = none
        rng = np.random.default_rng(0)
        for g in np.argsort(-votes)[: self.config.candidates]:
            mine = np.flatnonzero(self.owner[catalog] == g)
            if not len(mine):
                continue
            for k in rng.permutation(mine)[: self.config.hypotheses]:
                src = self.graphs[g].positions[self.vertices[catalog[k]]]
                r, t = kabsch(src, measured.positions[tri[query[k]]])
                score, pairs = self._score(measured, self.graphs[g], r, t)
                if score > best.score:
                    best = GraphMatch(self.graphs[g].name, score, pairs, r, t)
        if best.score < self.config.min_score:
            return GraphMatch(None, best.score, best.pairs, best.rotation, best.translation)
        return best


def graph_from_mesh(name: str, vertices, faces, operator: str = "cotangent", max_points: int = 30) -> KeypointGraph:
    """The keypoint graph of a mesh: its ``max_points`` strongest DoG keypoints (mean curvature, ``operator``)."""
    from prlearn.keypoints.dog import detect

    kp = detect(vertices, faces, operator)
    keep = np.argsort(-np.abs(kp.responses), kind="stable")[:max_points]
    return KeypointGraph(name, kp.positions[keep], kp.scales[keep])
