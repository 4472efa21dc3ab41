"""The classical image-to-identity chain, evaluated: keypoint-graph recognition on clean, noisy, re-meshed and
silhouette-reconstructed versions of the catalog objects (seed 000, sections 2.2 and 3.1).

Cases (rows of ``results.csv``):

- ``rigid``: the catalog graph itself under a random rigid motion, 20 % of its keypoints
  dropped, 5 spurious points inside its extent, 0.5 %-of-size noise (correspondences known:
  precision reported);
- ``vertex_noise``: Gaussian noise of ``level`` x mean edge on the mesh's vertices,
  keypoints detected again;
- ``remeshed``: an independent triangulation of the catalog mesh (MeshLab's isotropic
  remeshing, :func:`prlearn.mesh.remesh.isotropic_remesh`) at ``level`` x its vertex density
  (``remesh_resolutions``), under a random rigid motion, keypoints detected again; each row
  records the remeshed vertex count and the Hausdorff distance to the catalog mesh (as a
  fraction of its radius), so that the case is checked to be another mesh of the same
  surface. Skipped, with a warning, without pymeshlab;
- ``sfs_<method>``: the mesh carved from ``sfs_views`` rendered silhouettes at ``level`` px
  extent, its keypoint graph matched (the full classical chain);
- ``sfs_<method>_d2``: the same carved mesh identified by its D2 shape distribution
  (:mod:`prlearn.shape.identify`; ``d2_distance`` column);
- ``novel``: the held-out objects of :mod:`prlearn.catalog.novel`, in no catalog, as built
  (``level`` 0) and re-meshed at 100 % (``level`` 1, with pymeshlab), under a random rigid
  motion: the right answer is no match (``recognised``), any name is ``wrong``.

``candidate`` is the best-scoring catalog graph whether accepted or not, ``runner_up`` the
best other graph's score: with ``score`` they show how far each answer is from the
acceptance rule (:class:`prlearn.keypoints.graphs.MatchConfig`).

The CNN column of the summary comes from a trained run's evaluation (``prlearn.runs.Evaluation.vs_extent``)
(``cnn_run``): its crisp accuracy in the 2-px extent bin just below each silhouette extent.
The CNN is evaluated on the run's own test images of the same 14 objects, not on the
silhouettes.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from tqdm import tqdm

from prlearn.catalog import CatalogObject, load_catalog, select_objects
from prlearn.errors import PrlearnError, require
from prlearn.geometry.rotations import random_rotations
from prlearn.keypoints.graphs import GraphCatalog, GraphMatch, KeypointGraph, MatchConfig, graph_from_mesh, graph_size
from prlearn.keypoints.study import RepeatabilityConfig, study_meshes
from prlearn.mesh.clean import clean_mesh
from prlearn.mesh.operators import mean_edge_length, surface_radius
from prlearn.mesh.remesh import MISSING, hausdorff_distance, isotropic_remesh, remeshing_available
from prlearn.runs import Evaluation
from prlearn.shape.carving import EmptyHull, sphere_carving, voxel_hull
from prlearn.shape.identify import MAX_DISTANCE, ShapeCatalog, ShapeMatch
from prlearn.shape.silhouettes import silhouette_views
from prlearn.shape.study import METHODS as SFS_METHODS

log = logging.getLogger(__name__)

RESULT_COLUMNS = ["object", "kind", "case", "level", "trial", "predicted", "recognised", "wrong", "candidate", "score",
                  "runner_up", "precision", "vertices", "hausdorff", "d2_distance"]


@dataclass(frozen=True)
class RecognitionConfig:
    """Settings of ``scripts/graph_recognition.py`` (``conf/graph_recognition.yaml``)."""

    objects: tuple[str, ...] = ()  # empty: the 14 built-in objects (the catalog of graphs)
    edge_fraction: float = 0.06  # catalog meshes subdivided to edges <= 6 % of their radius
    remesh_resolutions: tuple[float, ...] = (1.0, 0.5)  # re-meshed case: vertex density relative to the catalog mesh
    trials: int = 3
    vertex_levels: tuple[float, ...] = (0.01, 0.02, 0.05, 0.1)  # x mean edge (the repeatability study's vertex levels)
    sfs_extents_px: tuple[float, ...] = (16.0, 32.0, 48.0)
    sfs_views: int = 30
    sfs_methods: tuple[str, ...] = ("sphere", "voxel")
    d2_max_distance: float = MAX_DISTANCE  # carved hulls are also identified by D2 (prlearn.shape.identify)
    novel: bool = True  # the held-out objects (prlearn.catalog.novel) must give no match
    seed: int = 0
    variant: str = "auto"
    cnn_run: str | None = None  # a trained run (its eval/) or an evaluation folder (out= of evaluate.py), for the CNN column

    def __post_init__(self) -> None:
        require(self.trials >= 1, f"graph_recognition.trials: must be >= 1, got {self.trials}")
        require(self.sfs_views >= 1, f"graph_recognition.sfs_views: must be >= 1, got {self.sfs_views}")
        require(self.edge_fraction > 0, f"graph_recognition.edge_fraction: must be > 0, got {self.edge_fraction}")
        require(all(r > 0 for r in self.remesh_resolutions), "graph_recognition.remesh_resolutions: must be > 0")
        require(set(self.sfs_methods) <= set(SFS_METHODS),
                f"graph_recognition.sfs_methods: must be among {SFS_METHODS}, got {list(self.sfs_methods)}")
        require(all(e > 0 for e in self.sfs_extents_px), "graph_recognition.sfs_extents_px: must be > 0")
        require(self.d2_max_distance > 0, f"graph_recognition.d2_max_distance: must be > 0, got {self.d2_max_distance}")
        if self.cnn_run is not None:
            cnn_accuracy(Path(self.cnn_run), 16.0)  # the one-line error for a folder that holds no evaluation


def _row(obj, kind, case, level, trial, result, truth, precision=float("nan"), vertices=0,
         hausdorff=float("nan")) -> dict:
    """One result: ``result`` a GraphMatch (``score``: inliers over the smaller graph; ``runner_up``: the best
    other graph's score) or a ShapeMatch (``d2_distance``: the L1 distance of the descriptors); ``truth`` None
    for an object in no catalog (the right answer is no match)."""
    shape = isinstance(result, ShapeMatch)
    return {"object": obj, "kind": kind, "case": case, "level": level, "trial": trial,
            "predicted": result.name or "", "recognised": result.name == truth,
            "wrong": result.name is not None and result.name != truth,
            "candidate": "" if shape else result.candidate or "",
            "score": float("nan") if shape else result.score,
            "runner_up": float("nan") if shape else result.runner_up, "precision": precision,
            "vertices": vertices, "hausdorff": hausdorff, "d2_distance": result.distance if shape else float("nan")}


def _moved(vertices: np.ndarray, radius: float, rng) -> np.ndarray:
    """Vertices under a random rigid motion: a Haar-random rotation and a shift of about ``radius``."""
    return vertices @ random_rotations(rng, 1)[0].T + rng.normal(size=3) * radius


def _remeshed_rows(mesh, index: GraphCatalog, config: RecognitionConfig, rng) -> list[dict]:
    """The re-meshed case at each of ``remesh_resolutions``: another triangulation, moved rigidly, matched."""
    rows = []
    radius = surface_radius(mesh.vertices, mesh.faces)
    for resolution in config.remesh_resolutions:
        v, f = isotropic_remesh(mesh.vertices, mesh.faces, resolution)
        distance = hausdorff_distance((mesh.vertices, mesh.faces), (v, f)) / radius
        result = index.match(graph_from_mesh("x", _moved(v, radius, rng), f))
        rows.append(_row(mesh.name, mesh.kind, "remeshed", resolution, 0, result, mesh.name, vertices=len(v),
                         hausdorff=distance))
    return rows


def _novel_rows(index: GraphCatalog, config: RecognitionConfig, remesh: bool, rng) -> list[dict]:
    """The held-out objects, in no catalog, as built and (with pymeshlab) re-meshed: each must be no match."""
    objects = load_catalog("novel")
    meshes = study_meshes(RepeatabilityConfig(meshes=tuple(o.name for o in objects), max_edge_fraction=config.edge_fraction),
                          objects)
    rows = []
    for mesh in meshes:
        radius = surface_radius(mesh.vertices, mesh.faces)
        versions = [(0.0, mesh.vertices, mesh.faces, 0)]
        if remesh:
            v, f = isotropic_remesh(mesh.vertices, mesh.faces, 1.0)
            versions.append((1.0, v, f, len(v)))
        for level, v, f, vertices in versions:
            result = index.match(graph_from_mesh("x", _moved(v, radius, rng), f))
            rows.append(_row(mesh.name, mesh.kind, "novel", level, 0, result, None, vertices=vertices))
    return rows


def _rigid(graph: KeypointGraph, rng) -> tuple[KeypointGraph, np.ndarray]:
    size = graph_size(graph)
    r, t = random_rotations(rng, 1)[0], rng.normal(size=3) * 5 * size
    keep = rng.random(len(graph.positions)) > 0.2
    p = graph.positions[keep] @ r.T + t + rng.normal(0, 0.005 * size, (keep.sum(), 3))
    extra = t + rng.uniform(-1.5 * size, 1.5 * size, (5, 3))
    scales = np.concatenate([graph.scales[keep], rng.uniform(graph.scales.min(), graph.scales.max(), 5)])
    return KeypointGraph("measured", np.vstack([p, extra]), scales), np.flatnonzero(keep)


def run_recognition(config: RecognitionConfig, progress: bool = True, catalog: list[CatalogObject] | None = None
                    ) -> tuple[list[dict], list[KeypointGraph]]:
    """Every case x level x trial for every object of ``catalog`` (the built-ins when None) that ``config`` names,
    and the catalog of their graphs."""
    catalog_objects = {o.name: o for o in select_objects(catalog or load_catalog(), list(config.objects),
                                                         "graph_recognition.objects")}
    names = tuple(catalog_objects)
    meshes = study_meshes(RepeatabilityConfig(meshes=names, max_edge_fraction=config.edge_fraction),
                          list(catalog_objects.values()))
    graphs = [graph_from_mesh(m.name, m.vertices, m.faces) for m in meshes]
    index = GraphCatalog(graphs, MatchConfig())
    shapes = ShapeCatalog(list(catalog_objects), [o.mesh for o in catalog_objects.values()], config.d2_max_distance)
    rng = np.random.default_rng(config.seed)
    remesh = bool(config.remesh_resolutions) and remeshing_available()
    if config.remesh_resolutions and not remesh:
        log.warning("recognition: skipping the re-meshed case: %s", MISSING)
    rows = []
    for mesh, graph in tqdm(list(zip(meshes, graphs)), desc="recognition", disable=not progress):
        obj = catalog_objects[mesh.name]
        for trial in range(config.trials):
            measured, kept = _rigid(graph, rng)
            result = index.match(measured)
            truth_of = {c: m for m, c in enumerate(kept)}
            precision = float(np.mean([truth_of.get(c) == m for m, c in result.pairs])) if len(result.pairs) else 0.0
            rows.append(_row(mesh.name, mesh.kind, "rigid", 0.0, trial, result, mesh.name, precision))
            edge = mean_edge_length(mesh.vertices, mesh.faces)
            for level in config.vertex_levels:
                noisy = mesh.vertices + rng.normal(0, level * edge, mesh.vertices.shape)
                result = index.match(graph_from_mesh("x", noisy @ random_rotations(rng, 1)[0].T, mesh.faces))
                rows.append(_row(mesh.name, mesh.kind, "vertex_noise", level, trial, result, mesh.name))
        if remesh:
            rows += _remeshed_rows(mesh, index, config, rng)
        for extent in config.sfs_extents_px:
            views = silhouette_views(obj, config.sfs_views, extent, config.seed, variant=config.variant)
            for method in config.sfs_methods:
                graph_result, shape_result = _identify_carved(views, method, 1.25 * obj.bounding_radius_m, index, shapes)
                rows.append(_row(mesh.name, mesh.kind, f"sfs_{method}", extent, 0, graph_result, mesh.name))
                rows.append(_row(mesh.name, mesh.kind, f"sfs_{method}_d2", extent, 0, shape_result, mesh.name))
    if config.novel:
        rows += _novel_rows(index, config, remesh, rng)
    return rows, graphs


def _identify_carved(views, method: str, radius: float, index: GraphCatalog,
                     shapes: ShapeCatalog) -> tuple[GraphMatch, ShapeMatch]:
    """The answers of the graph catalog and of the D2 catalog for the surface carved from ``views``.

    No answer where there is nothing to describe: an empty hull (both), or a hull of a few
    voxels, too coarse for the graph's scale ladder (Voyager at 32 px: its 1.5 m bus is all
    that survives; the D2 catalog still answers for it).
    """
    try:
        carved = sphere_carving(views, radius) if method == "sphere" else voxel_hull(views, radius, 64)[1]
    except EmptyHull as exc:
        log.warning("recognition: nothing carved by %s carving (%s): no match", method, exc)
        return GraphMatch.nothing(), ShapeMatch(None, float("nan"), float("nan"))
    cv, cf, _ = clean_mesh(carved.vertices, carved.faces)
    try:
        graph_result = index.match(graph_from_mesh("x", cv, cf))
    except PrlearnError as exc:
        log.warning("recognition: no graph from %s carving (%s): no match", method, exc)
        graph_result = GraphMatch.nothing()
    return graph_result, shapes.identify(trimesh.Trimesh(cv, cf, process=False))


def cnn_accuracy(folder: Path, extent_px: float) -> float:
    """Crisp accuracy of a trained run in the extent bin [lo, hi) with lo < ``extent_px`` <= hi (``folder``: an
    evaluation, ``scripts/evaluate.py ... out=DIR``, or a trained run whose own ``RUN/eval`` it reads)."""
    try:
        rows = Evaluation.find(folder).vs_extent
    except PrlearnError as exc:
        raise PrlearnError(f"graph_recognition.cnn_run: {exc}") from None
    inside = [r for r in rows if r.sensor == "crisp" and r.extent_lo_px < extent_px <= r.extent_hi_px]
    return float(inside[0].accuracy) if inside else float("nan")


def summary(rows: list[dict], config: RecognitionConfig) -> list[dict]:
    """Recognition and wrong-answer rates per case and level (and the CNN at the silhouettes' extents)."""
    out = []
    for case, level in sorted({(r["case"], r["level"]) for r in rows}, key=lambda k: (k[0], k[1])):
        sel = [r for r in rows if (r["case"], r["level"]) == (case, level)]
        precision = [r["precision"] for r in sel if r["recognised"] and np.isfinite(r["precision"])]
        cnn = cnn_accuracy(Path(config.cnn_run), level) if config.cnn_run and case.startswith("sfs") else float("nan")
        out.append({"case": case, "level": level, "n": len(sel),
                    "recognised": float(np.mean([r["recognised"] for r in sel])),
                    "wrong": float(np.mean([r["wrong"] for r in sel])),
                    "precision": float(np.mean(precision)) if precision else float("nan"), "cnn_accuracy": cnn})
    return out
