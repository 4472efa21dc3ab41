"""Keypoint repeatability study (seed 000, section 2.1 and its Fig. 3): every detector under signal and vertex noise.

For each mesh (catalog objects, remeshed to a bounded edge length; the Stanford bunny when
pymeshlab is installed) the model keypoints come from the clean mesh. Monte Carlo trials
then perturb it in two ways and detect again:

- ``signal``: Gaussian noise of ``level`` x std(H) added to the mean-curvature signal,
  vertex positions fixed (the operator is built once per mesh); ``levels`` 0.1-0.5;
- ``vertex``: Gaussian noise of ``level`` x mean edge length added to every vertex
  coordinate, operator and curvature recomputed on the noisy mesh; ``vertex_levels``
  0.01-0.2 (curvature amplifies position noise by 1 / edge: at 0.1 edge the noise in H
  already exceeds the signal of a 10k-vertex asteroid several times).

Model and scene keypoints are compared at the clean positions of their vertices
(correspondence by vertex index is known; Harris3D's refined points are snapped to vertices), with both thresholds of
:mod:`prlearn.keypoints.repeatability`. A noisy scene can hold many more extrema than the
model, and a dense enough scene repeats any model by chance, so the scene is first cut to
the model's count, strongest |response| first (``match_count``; off: every scene keypoint).
Detectors: DoG on each LBO (``dog_<operator>``),
Harris3D with PCL semantics (``harris3d``, radius ``harris_radius_edges`` mean edges,
which ignores the signal, so it enters the vertex-noise experiment only) and the
Sipiran-Bustos mesh Harris3D (``harris3d_mesh``, same).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import trimesh
from tqdm import tqdm

from prlearn.catalog import CatalogObject, load_catalog
from prlearn.errors import require
from prlearn.keypoints.dog import DogConfig, space_keypoints
from prlearn.keypoints.harris import harris3d, harris3d_mesh
from prlearn.keypoints.keypoint_set import Keypoints
from prlearn.keypoints.repeatability import THRESHOLDS, repeatability
from prlearn.keypoints.scale_space import ScaleSpaceConfig, build_scale_space
from prlearn.mesh.clean import clean_mesh
from prlearn.mesh.curvature import mean_curvature
from prlearn.mesh.operators import KINDS, laplacian, mean_edge_length, surface_radius
from prlearn.mesh.samples import bunny_path, stanford_bunny

EXPERIMENTS = ("signal", "vertex")
RESULT_COLUMNS = ["mesh", "kind", "vertices", "detector", "experiment", "level", "trial", "threshold", "absolute",
                  "relative", "scale", "model_count", "scene_count"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RepeatabilityConfig:
    """Settings of ``scripts/repeatability.py`` (``conf/repeatability.yaml``)."""

    # catalog names, or bunny (needs the [meshlab] extra)
    meshes: tuple[str, ...] = ("bunny", "bennu", "itokawa", "cassini", "hubble")
    operators: tuple[str, ...] = KINDS
    harris: bool = True  # Harris3D (PCL semantics) and the Sipiran-Bustos mesh Harris3D, vertex noise only
    levels: tuple[float, ...] = (0.1, 0.2, 0.3, 0.4, 0.5)  # signal noise, x std of the mean curvature
    vertex_levels: tuple[float, ...] = (0.01, 0.02, 0.05, 0.1, 0.2)  # vertex noise, x mean edge length (one per signal level)
    trials: int = 2  # Monte Carlo trials per mesh and noise level
    seed: int = 0
    max_edge_fraction: float = 0.06  # catalog meshes subdivided to edges <= 6 % of their bounding radius
    harris_radius_edges: float = 6.0  # Harris3D radius, in mean edge lengths
    octaves: int | None = None  # None: the ladder in object units (ScaleSpaceConfig); 4: the seed's, from one edge
    levels_per_octave: int = 3
    contrast: float = 0.03  # DoG extrema kept above 3 % of the level's robust max |DoG| (99.5th percentile)
    match_count: bool = True  # noisy scenes cut to the model's keypoint count, strongest first

    def __post_init__(self) -> None:
        unknown = sorted(set(self.operators) - set(KINDS))
        require(not unknown, f"study.operators: unknown {unknown}; known: {list(KINDS)}")
        require(self.trials >= 1, "study.trials: must be >= 1")
        require(all(lv >= 0 for lv in self.levels + self.vertex_levels), "study.levels: noise levels must be >= 0")
        require(len(self.levels) == len(self.vertex_levels), "study.vertex_levels: one per entry of study.levels")


@dataclass(frozen=True)
class StudyMesh:
    name: str
    kind: str
    vertices: np.ndarray
    faces: np.ndarray


#: Why the Stanford bunny can be missing, and how to get it.
BUNNY_MISSING = "the Stanford bunny comes with pymeshlab, which is not installed (pip install -e '.[meshlab]')"


def unavailable_meshes(config: RepeatabilityConfig) -> dict[str, str]:
    """The configured meshes this machine cannot provide, each with the reason and the remedy."""
    return {"bunny": BUNNY_MISSING} if "bunny" in config.meshes and bunny_path() is None else {}


def study_meshes(config: RepeatabilityConfig, catalog: list[CatalogObject] | None = None) -> list[StudyMesh]:
    """The configured meshes, cleaned; objects of ``catalog`` (the built-ins when None) subdivided to edges
    <= ``max_edge_fraction`` x radius."""
    catalog = {o.name: o for o in catalog or load_catalog()}
    out = []
    for name in config.meshes:
        if name == "bunny":
            if bunny_path() is None:
                log.warning("repeatability: skipping the bunny: %s", BUNNY_MISSING)
                continue
            v, f = stanford_bunny()
            kind = "bunny"
        else:
            require(name in catalog, f"study.meshes: unknown mesh {name!r}; known: bunny, {sorted(catalog)}")
            obj = catalog[name]
            radius = obj.bounding_radius_m
            v, f = trimesh.remesh.subdivide_to_size(obj.mesh.vertices, obj.mesh.faces,
                                                    config.max_edge_fraction * radius)
            kind = obj.kind
        v, f, _ = clean_mesh(v, f)
        out.append(StudyMesh(name, kind, v, f))
    require(bool(out), "study.meshes: nothing to study")
    return out


class DogDetector:
    """DoG keypoints of one operator on one mesh; the operator is cached for signal-noise trials."""

    def __init__(self, mesh: StudyMesh, operator: str, config: RepeatabilityConfig):
        self.operator, self.config, self.faces = operator, config, mesh.faces
        self.ladder = ScaleSpaceConfig(config.levels_per_octave, octaves=config.octaves)
        self.clean = self.operator_for(mesh.vertices)

    def operator_for(self, vertices: np.ndarray):
        """(L, M, diffusion times) of this detector's operator on ``vertices``."""
        stiffness, mass = laplacian(vertices, self.faces, self.operator)
        return stiffness, mass, self.ladder.times(mean_edge_length(vertices, self.faces), surface_radius(vertices, self.faces))

    def __call__(self, vertices: np.ndarray, signal: np.ndarray, operator=None) -> Keypoints:
        stiffness, mass, times = operator or self.clean
        space = build_scale_space(stiffness, mass, signal, times)
        return space_keypoints(space, vertices, self.faces, DogConfig(self.config.contrast))


def _compare(model: Keypoints, scene: Keypoints, clean_vertices: np.ndarray, edge: float, match_count: bool) -> dict:
    if match_count:
        scene = scene.strongest(len(model))
    model, scene = (Keypoints(k.indices, clean_vertices[k.indices], k.scales, k.responses, k.levels)
                    for k in (model, scene))  # both at their vertices' clean positions
    out = {}
    for threshold in THRESHOLDS:
        r = repeatability(model, scene, threshold, mean_edge=edge)
        out[threshold] = {"absolute": r.absolute, "relative": r.relative, "scale": r.scale,
                          "model_count": r.model_count, "scene_count": r.scene_count}
    return out


def _rows(mesh: StudyMesh, detector: str, experiment: str, level: float, trial: int, result: dict) -> list[dict]:
    return [{"mesh": mesh.name, "kind": mesh.kind, "vertices": len(mesh.vertices), "detector": detector,
             "experiment": experiment, "level": level, "trial": trial, "threshold": t, **values}
            for t, values in result.items()]


def study_mesh(mesh: StudyMesh, config: RepeatabilityConfig, rng: np.random.Generator, bar=None) -> list[dict]:
    """Every detector x experiment x level x trial on one mesh."""
    v, f = mesh.vertices, mesh.faces
    edge = mean_edge_length(v, f)
    h_clean = mean_curvature(v, f)
    rows, mc = [], config.match_count
    detectors = {f"dog_{op}": DogDetector(mesh, op, config) for op in config.operators}
    harris_radius = config.harris_radius_edges * edge
    geometric = {"harris3d": lambda verts: harris3d(verts, f, harris_radius),
                 "harris3d_mesh": lambda verts: harris3d_mesh(verts, f)} if config.harris else {}
    models = {name: det(v, h_clean) for name, det in detectors.items()}
    models.update({name: det(v) for name, det in geometric.items()})
    for level, vertex_level in zip(config.levels, config.vertex_levels):
        for trial in range(config.trials):
            noisy_h = h_clean + rng.normal(0, level * np.std(h_clean), len(v))
            noisy_v = v + rng.normal(0, vertex_level * edge, v.shape)
            noisy_v_h = mean_curvature(noisy_v, f)
            for name, det in detectors.items():
                rows += _rows(mesh, name, "signal", level, trial, _compare(models[name], det(v, noisy_h), v, edge, mc))
                scene = det(noisy_v, noisy_v_h, det.operator_for(noisy_v))
                rows += _rows(mesh, name, "vertex", vertex_level, trial, _compare(models[name], scene, v, edge, mc))
            for name, det in geometric.items():
                rows += _rows(mesh, name, "vertex", vertex_level, trial,
                              _compare(models[name], det(noisy_v), v, edge, mc))
            if bar is not None:
                bar.update(1)
    return rows


def run_repeatability(config: RepeatabilityConfig, progress: bool = True,
                      catalog: list[CatalogObject] | None = None) -> list[dict]:
    """All result rows (``RESULT_COLUMNS``) of the study, on meshes of ``catalog`` (the built-ins when None)."""
    meshes = study_meshes(config, catalog)
    rng = np.random.default_rng(config.seed)
    rows = []
    with tqdm(total=len(meshes) * len(config.levels) * config.trials, desc="repeatability",
              disable=not progress) as bar:
        for mesh in meshes:
            rows += study_mesh(mesh, config, rng, bar)
    return rows


def median_table(rows: list[dict], threshold: str = "half_scale") -> list[dict]:
    """Median relative and scale repeatability over meshes and trials, per detector x experiment x level."""
    keys = sorted({(r["detector"], r["experiment"], r["level"]) for r in rows if r["threshold"] == threshold})
    out = []
    for detector, experiment, level in keys:
        sel = [r for r in rows if (r["detector"], r["experiment"], r["level"], r["threshold"])
               == (detector, experiment, level, threshold)]
        out.append({"detector": detector, "experiment": experiment, "level": level, "threshold": threshold,
                    "median_relative": float(np.median([r["relative"] for r in sel])),
                    "median_scale": float(np.median([r["scale"] for r in sel])),
                    "median_model_count": float(np.median([r["model_count"] for r in sel])), "n": len(sel)})
    return out
