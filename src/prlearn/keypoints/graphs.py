"""Keypoint graphs and their matching: a frame-independent fingerprint of an object (seed 000, section 3.1).

A keypoint graph has the keypoints' positions and scales as vertex values and their
Euclidean distances as edge values, so it does not depend on the object frame. Matching a
measured set against a catalog follows star-tracker and LIDAR-reflector identification:

1. Invariant features. Every triangle of (up to ``max_points``) keypoints gives its sorted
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
   (within ``scale_tol`` x s), paired one-to-one by the assignment of least total distance,
   wins, and its motion is fitted again on all its inlier pairs.

The score is that inlier count over min(measured, catalog) size. The best graph is the
answer only when it is also distinct from the next-best graph, as in Lowe's ratio test
(Lowe 2004, "Distinctive image features from scale-invariant keypoints", section 7.1): its
score must be at least ``min_ratio`` x the best score of any other candidate graph. Below
``min_score``, below that ratio, with fewer than ``min_inliers`` consistent pairs (three
pairs always fit a rigid motion exactly, so a tiny measured set would otherwise score 1),
or with fewer than 3 measured points, the answer is an explicit "no match". Triangles make
the vote robust to missing and spurious keypoints; the rigid check then rejects the chance
triangle matches that voting alone would count. This is the same two-stage design as
star-tracker lost-in-space algorithms.
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

from prlearn.errors import PrlearnError, require
from prlearn.files import atomic_writer
from prlearn.keypoints.dog import DogConfig, detect
from prlearn.keypoints.scale_space import ScaleSpaceConfig
from prlearn.mesh.operators import surface_centroid

log = logging.getLogger(__name__)

#: Vertex signals a keypoint graph can be built on (:func:`graph_signal`).
GRAPH_SIGNALS = ("radial", "mean_curvature")
#: The graphs' ladder, 5-100 % of the surface radius. Its floor: every mesh with edges up to 5 % of the radius
#: resolves all of it, so two triangulations of one surface at different densities give keypoints on the same
#: levels (from 2 %, the finest levels exist on the denser mesh only). Its top: the tips of an elongated body and
#: the ends of a boom are features at the scale of the whole object, whose DoG grows up to about the radius; a
#: ladder that stops at half of it has its largest response on the top level, which is no extremum.
GRAPH_SCALE_SPACE = ScaleSpaceConfig(sigma_min_fraction=0.05, sigma_max_fraction=1.0)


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
    into the measured frame: measured ~ rotation @ catalog + translation. ``candidate`` is the
    best-scoring graph whether accepted or not (``name`` when accepted; None when no graph has
    a consistent pair), ``runner_up`` the
    best score of any other candidate graph (0 where there was none).
    """

    name: str | None
    score: float
    pairs: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    runner_up: float = 0.0
    candidate: str | None = None

    @classmethod
    def nothing(cls) -> GraphMatch:
        """No match, no pairs, the identity pose: the answer where there is nothing to match."""
        return cls(None, 0.0, np.zeros((0, 2), dtype=int), np.eye(3), np.zeros(3))


@dataclass(frozen=True)
class MatchConfig:
    """Matcher tolerances (fractions of a catalog graph's size) and budget."""

    distance_tol: float = 0.05
    scale_tol: float = 0.15
    max_points: int = 50
    candidates: int = 3
    hypotheses: int = 300
    min_score: float = 0.5
    min_ratio: float = 1.5  # best score over the runner-up graph's (Lowe's ratio test)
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


def _unusable(graph: KeypointGraph) -> str:
    """Why ``graph`` cannot be matched ("" when it can): a triangle needs 3 keypoints, a size needs 2 places."""
    if len(graph.positions) < 3:
        return f"{len(graph.positions)} keypoints (a match needs at least 3)"
    return "all its keypoints at one point" if graph_size(graph) == 0 else ""


class GraphCatalog:
    """Per-graph triangle indices over a catalog of keypoint graphs.

    A graph that cannot match (fewer than 3 keypoints, or all at one point) is left out by
    name, with a warning, and listed in ``skipped``; the others are still indexed.
    """

    def __init__(self, graphs: list[KeypointGraph], config: MatchConfig = MatchConfig()):
        require(len(graphs) > 0, "catalog: no keypoint graphs")
        self.config = config
        self.skipped = {g.name: reason for g in graphs if (reason := _unusable(g))}  # name -> why it cannot match
        for name, reason in self.skipped.items():
            log.warning("catalog: skipping graph %r: %s", name, reason)
        self.graphs = [g for g in graphs if g.name not in self.skipped]
        require(len(self.graphs) > 0, f"catalog: no usable keypoint graph ({self.skipped})")
        self.sizes, self.vertices, self.trees = [], [], []
        for graph in self.graphs:
            size = graph_size(graph)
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

    def _refine(self, measured: KeypointGraph, g: int, best: GraphMatch) -> GraphMatch:
        """Graph ``g``'s best pose fitted again on all its inlier pairs (Kabsch), kept where it scores no lower."""
        if len(best.pairs) < 3:
            return best
        r, t = kabsch(self.graphs[g].positions[best.pairs[:, 1]], measured.positions[best.pairs[:, 0]])
        score, pairs = self._score(measured, g, r, t)
        return GraphMatch(best.name, score, pairs, r, t) if score >= best.score else best

    def match(self, measured: KeypointGraph) -> GraphMatch:
        """Identify ``measured`` (positions in any frame, metric); an explicit no-match below ``min_score``, below
        ``min_ratio`` x the runner-up's score, or with fewer than ``min_inliers`` pairs."""
        if len(measured.positions) < 3:
            return GraphMatch.nothing()
        features, tri = _triangles(measured, self.config.max_points)
        hits = []
        for g, tree in enumerate(self.trees):
            found = tree.query_ball_point(self._normalise(features, self.sizes[g]), r=1.0)
            query = np.repeat(np.arange(len(found)), [len(h) for h in found])
            hits.append((query, np.concatenate([np.asarray(h, dtype=int) for h in found]) if len(query) else query))
        votes = np.array([len(q) for q, _ in hits])
        rng = np.random.default_rng(0)
        per_graph = [self._refine(measured, g, self._best_pose(measured, g, *hits[g], tri, rng))
                     for g in np.argsort(-votes)[: self.config.candidates]]
        per_graph.sort(key=lambda m: -m.score)
        best, runner_up = per_graph[0], per_graph[1].score if len(per_graph) > 1 else 0.0
        accepted = (best.score >= self.config.min_score and best.score >= self.config.min_ratio * runner_up
                    and len(np.unique(best.pairs[:, 0])) >= self.config.min_inliers)
        return GraphMatch(best.name if accepted else None, best.score, best.pairs, best.rotation, best.translation,
                          runner_up, best.name if best.score > 0 else None)

    def _best_pose(self, measured: KeypointGraph, g: int, query: np.ndarray, catalog: np.ndarray, tri: np.ndarray,
                   rng) -> GraphMatch:
        """The best of up to ``hypotheses`` triangle-pair poses of catalog graph ``g`` (Kabsch on the 3 pairs)."""
        best = GraphMatch(self.graphs[g].name, 0.0, np.zeros((0, 2), dtype=int), np.eye(3), np.zeros(3))
        for k in rng.permutation(len(query))[: self.config.hypotheses]:
            r, t = kabsch(self.graphs[g].positions[self.vertices[g][catalog[k]]], measured.positions[tri[query[k]]])
            score, pairs = self._score(measured, g, r, t)
            if score > best.score:
                best = GraphMatch(self.graphs[g].name, score, pairs, r, t)
        return best


def graph_signal(vertices, faces, signal: str) -> np.ndarray | None:
    """The vertex signal a graph's keypoints are detected on (None: :func:`detect`'s mean curvature).

    ``radial``: the distance from the surface's area-weighted centroid over the surface radius,
    a function of the position on the surface alone, so its diffusion is the same on any
    triangulation of it; its DoG extrema are the bulges, lobes, tips and corners of the shape
    at each scale. ``mean_curvature``: the seed's signal, concentrated on a spacecraft's sharp
    edges, where its discrete value depends on how each edge is triangulated.
    """
    require(signal in GRAPH_SIGNALS, f"signal: must be one of {GRAPH_SIGNALS}, got {signal!r}")
    if signal == "mean_curvature":
        return None
    v = np.asarray(vertices, dtype=float)
    distance = np.linalg.norm(v - surface_centroid(v, np.asarray(faces)), axis=1)
    return distance / distance.max()


def graph_from_mesh(name: str, vertices, faces, operator: str = "cotangent", max_points: int = 50,
                    signal: str = "radial", min_points: int = 12, scale_space: ScaleSpaceConfig = GRAPH_SCALE_SPACE,
                    dog: DogConfig = DogConfig()) -> KeypointGraph:
    """The keypoint graph of a mesh: its ``max_points`` strongest DoG keypoints of ``signal`` (:func:`graph_signal`).

    Where the signal has fewer than ``min_points`` extrema (a smooth elongated asteroid has
    few bulges), the strongest mean-curvature keypoints fill the graph up to ``min_points``.
    ``operator``, ``scale_space`` and ``dog`` go to :func:`prlearn.keypoints.detect`; the
    default ladder (:data:`GRAPH_SCALE_SPACE`) runs from 5 % to 100 % of the surface radius.
    """
    kp = detect(vertices, faces, operator, graph_signal(vertices, faces, signal), scale_space, dog).strongest(max_points)
    positions, scales = kp.positions, kp.scales
    if signal != "mean_curvature" and len(kp) < min(min_points, max_points):
        extra = detect(vertices, faces, operator, None, scale_space, dog).strongest(min(min_points, max_points) - len(kp))
        positions, scales = np.vstack([positions, extra.positions]), np.concatenate([scales, extra.scales])
    return KeypointGraph(name, positions, scales)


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
