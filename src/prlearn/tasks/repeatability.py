"""What ``scripts/repeatability.py`` writes: result tables, the Fig. 3 curves, a Fig. 2 picture, report.json."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from prlearn.catalog import CatalogObject, load_catalog
from prlearn.errors import require
from prlearn.files import write_csv, write_json
from prlearn.keypoints.dog import detect
from prlearn.keypoints.study import (
    RESULT_COLUMNS,
    RepeatabilityConfig,
    median_table,
    run_repeatability,
    study_meshes,
    unavailable_meshes,
)
from prlearn.mesh.operators import KINDS
from prlearn.schema import build, defaults_of
from prlearn.tasks import register_defaults
from prlearn.viz.keypoints import render_keypoints
from prlearn.viz.repeatability import plot_repeatability


@dataclass(frozen=True)
class KeypointPictureConfig:
    """The Fig. 2-like picture (``picture`` in ``conf/repeatability.yaml``)."""

    mesh: str = "bunny"  # falls back to the first study mesh without pymeshlab
    operator: str = "mesh"
    size_px: int = 512
    spp: int = 32
    max_keypoints: int = 300  # the strongest |response| (all are saved to keypoints.ply)
    view: tuple[float, float, float] = (0.4, 0.3, 1.0)  # camera direction from the mesh centre (mesh frame)
    variant: str = "auto"

    def __post_init__(self) -> None:
        require(self.operator in KINDS, f"picture.operator: must be one of {list(KINDS)}, got {self.operator!r}")
        require(self.size_px >= 16, f"picture.size_px: must be >= 16, got {self.size_px}")
        require(self.spp >= 1, f"picture.spp: must be >= 1, got {self.spp}")
        require(self.max_keypoints >= 1, f"picture.max_keypoints: must be >= 1, got {self.max_keypoints}")


def _headline(table: list[dict]) -> list[str]:
    lines = []
    for experiment in ("signal", "vertex"):
        sel = [r for r in table if r["experiment"] == experiment]
        for detector in sorted({r["detector"] for r in sel}):
            curve = sorted((r for r in sel if r["detector"] == detector), key=lambda r: r["level"])
            values = ", ".join(f"{r['median_relative']:.2f}" for r in curve)
            levels = ", ".join(f"{r['level']:g}" for r in curve)
            lines.append(f"{experiment} noise, {detector}: relative repeatability {values} (levels {levels})")
    return lines


def picture_outputs(study: RepeatabilityConfig, picture: KeypointPictureConfig, out: Path,
                    catalog: list[CatalogObject] | None = None) -> dict:
    """Detect on the picture's mesh and render it; the keypoints also go to ``keypoints.ply``."""
    candidates = (picture.mesh, *(m for m in study.meshes if m != picture.mesh))
    mesh = study_meshes(replace(study, meshes=candidates), catalog)[0]  # the bunny is skipped without pymeshlab
    keypoints = detect(mesh.vertices, mesh.faces, picture.operator)
    keypoints.save(out / "keypoints.ply")
    render_keypoints(mesh.vertices, mesh.faces, keypoints.strongest(picture.max_keypoints), out / "keypoints.png",
                     picture.size_px, picture.spp, picture.view, picture.variant)
    return {"mesh": mesh.name, "operator": picture.operator, "keypoints": len(keypoints),
            "scales": [float(np.min(keypoints.scales)), float(np.max(keypoints.scales))] if len(keypoints) else []}


def repeatability_outputs(study: RepeatabilityConfig, picture: KeypointPictureConfig, out: Path,
                          progress: bool = True, catalog: list[CatalogObject] | None = None) -> dict:
    """Run the study and the picture on meshes of ``catalog`` (the built-ins when None); write every output into
    ``out``; return the report."""
    rows = run_repeatability(study, progress, catalog)
    write_csv(out / "results.csv", rows, RESULT_COLUMNS)
    tables = {t: median_table(rows, t) for t in ("half_scale", "edges")}
    write_csv(out / "median.csv", tables["half_scale"] + tables["edges"], list(tables["half_scale"][0]))
    plot_repeatability(tables["half_scale"], out / "repeatability_half_scale.png",
                       "Keypoint repeatability, l_d = sigma / 2 (median over meshes and trials)")
    plot_repeatability(tables["edges"], out / "repeatability_edges.png",
                       "Keypoint repeatability, l_d = 2 mean edges (median over meshes and trials)")
    report = {"meshes": sorted({(r["mesh"], r["vertices"]) for r in rows}), "skipped": unavailable_meshes(study),
              "median": tables,
              "picture": picture_outputs(study, picture, out, catalog), "headline": _headline(tables["half_scale"])}
    write_json(out / "report.json", report)
    return report



def run_repeatability_study(cfg: dict, out: Path) -> dict:
    """``scripts/repeatability.py``: the study and the picture of ``cfg`` into ``out``; returns the report."""
    study = build(RepeatabilityConfig, cfg["study"], "study")
    picture = build(KeypointPictureConfig, cfg["picture"], "picture")
    catalog = load_catalog(cfg["catalog"]["path"])
    known = {o.name for o in catalog} | {"bunny"}
    require(picture.mesh in known, f"picture.mesh: unknown mesh {picture.mesh!r}; known: {sorted(known)}")
    return repeatability_outputs(study, picture, out, cfg["progress"], catalog)


register_defaults("repeatability", {"study": defaults_of(RepeatabilityConfig()),
                                     "picture": defaults_of(KeypointPictureConfig())})
