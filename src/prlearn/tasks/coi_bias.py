"""What ``scripts/coi_bias.py`` writes: the analytic curves and checks, the primitive tables, the catalog study.

Every function writes into ``out`` (CSV, PNG, NPZ) and returns the JSON-ready figures it
measured, so the script only composes them into ``report.json``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from prlearn.coi.primitives import Box, Cylinder, Ellipsoid
from prlearn.coi.sphere import LAWS, centroid_offset, lunar_lambert
from prlearn.coi.study import METHODS, SUMMARY_COLUMNS, StudyConfig, run_study
from prlearn.coi.table import OffsetTable
from prlearn.coi.validation import render_sphere_offsets
from prlearn.config import dataset_spec
from prlearn.errors import require
from prlearn.files import write_csv, write_json
from prlearn.render.dataset import ensure_dataset
from prlearn.render.store import StoredDataset
from prlearn.schema import build, check_types, defaults_of
from prlearn.tasks import register_defaults
from prlearn.viz.coi import plot_perspective_error, plot_primitive_offsets, plot_sphere_offsets, plot_study

#: The primitives tabulated by default: shapes of the seed's programme, in arbitrary length units.
PRIMITIVES = {"ellipsoid 1:0.7:0.5": Ellipsoid((1.0, 0.7, 0.5)), "box 2:1.2:0.8": Box((1.0, 0.6, 0.4)),
              "cylinder r0.5 h2": Cylinder(0.5, 1.0)}


@dataclass(frozen=True)
class RenderCheckConfig:
    """Rendered sphere check settings (``analytic.render_check``)."""

    phases_deg: tuple[float, ...] = (30.0, 60.0, 90.0, 120.0)
    size_px: float = 160.0
    range_over_radius: float = 1000.0
    spp: int = 64
    variant: str = "auto"

    def __post_init__(self) -> None:
        where = "analytic.render_check"
        require(all(0.0 <= p < 180.0 for p in self.phases_deg) and self.phases_deg,
                f"{where}.phases_deg: need phase angles in [0, 180) deg, got {list(self.phases_deg)}")
        require(1.0 <= self.size_px <= 4096.0, f"{where}.size_px: must be in [1, 4096] px, got {self.size_px}")
        require(self.range_over_radius > 1.0, f"{where}.range_over_radius: must be > 1 (outside the sphere), got "
                f"{self.range_over_radius}")
        require(self.spp >= 1, f"{where}.spp: must be >= 1 (samples per pixel), got {self.spp}")


@dataclass(frozen=True)
class PrimitiveTableConfig:
    """Offset-table settings (``analytic.primitives``)."""

    n_attitudes: int = 1024
    resolution: int = 96
    phase_step_deg: float = 5.0
    max_phase_deg: float = 175.0

    def __post_init__(self) -> None:
        where = "analytic.primitives"
        require(self.n_attitudes >= 1, f"{where}.n_attitudes: must be >= 1, got {self.n_attitudes}")
        require(self.resolution >= 8, f"{where}.resolution: must be >= 8 px, got {self.resolution}")
        require(self.phase_step_deg > 0, f"{where}.phase_step_deg: must be > 0, got {self.phase_step_deg}")
        require(0 < self.max_phase_deg < 180, f"{where}.max_phase_deg: must be in (0, 180), got {self.max_phase_deg}")


def analytic_outputs(out: Path, check: RenderCheckConfig) -> dict:
    """Sphere offsets table and figure, the perspective-error figure and the rendered check (CSV)."""
    phases = np.arange(0.0, 180.0, 5.0)
    laws = {**{law: law for law in LAWS}, "lunar_lambert_0.5": lunar_lambert(0.5)}
    write_csv(out / "sphere_offsets.csv",
              [{"phase_deg": p, **{k: float(centroid_offset(np.radians(p), law)) for k, law in laws.items()}}
               for p in phases], ["phase_deg", *laws])
    checks = [render_sphere_offsets(law, check.phases_deg, check.size_px, check.range_over_radius, check.spp,
                                    check.variant) for law in ("lambert", "lommel_seeliger")]
    rows = [{"law": c.law, "phase_deg": float(p), "rendered": float(r), "analytic": float(a),
             "relative_error_pct": float(100 * e)}
            for c in checks for p, r, a, e in zip(c.phase_deg, c.rendered, c.analytic, c.relative_error)]
    write_csv(out / "render_check.csv", rows, list(rows[0]))
    plot_sphere_offsets(out / "sphere_offsets.png", checks)
    plot_perspective_error(out / "perspective_error.png")
    return {"offsets_at": {law: {f"{p:g}": float(centroid_offset(np.radians(p), law)) for p in (30, 60, 90, 120)}
                           for law in LAWS},
            "render_check_max_relative_error_pct": float(max(abs(r["relative_error_pct"]) for r in rows))}


def primitive_outputs(out: Path, config: PrimitiveTableConfig, progress: bool = True) -> dict:
    """One offset table per primitive x law (``tables/*.npz``), their figure and attitude-mean CSV."""
    phases = np.radians(np.arange(0.0, config.max_phase_deg + 1e-9, config.phase_step_deg))
    (out / "tables").mkdir(parents=True, exist_ok=True)
    tables, rows = {}, []
    for name, primitive in PRIMITIVES.items():
        for law in LAWS:
            table = OffsetTable.build(primitive, law, phases, config.n_attitudes, resolution=config.resolution,
                                      progress=progress)
            table.save(out / "tables" / f"{name.split(' ')[0]}_{law}.npz")
            tables[(name, law)] = table
            stats = table.attitude_statistics()
            rows += [{"primitive": name, "law": law, "phase_deg": float(np.degrees(g)),
                      **{k: float(v[i]) for k, v in stats.items()}} for i, g in enumerate(phases)]
    write_csv(out / "primitive_offsets.csv", rows, list(rows[0]))
    plot_primitive_offsets(tables, out / "primitive_offsets.png")
    return {"tables": sorted(str(p.name) for p in (out / "tables").glob("*.npz"))}


def _headline(rows: list[dict]) -> dict:
    pick = {(r["group"], r["label"], r["method"]): r for r in rows}
    kinds = sorted({r["label"] for r in rows if r["group"] == "kind"})
    return {kind: {m: {"mean_px": round(pick[("kind", kind, m)]["mean_px"], 3),
                       "median_px": round(pick[("kind", kind, m)]["median_px"], 3),
                       "mean_urad": round(pick[("kind", kind, m)]["mean_urad"], 1),
                       "mean_along_px": round(pick[("kind", kind, m)]["mean_along_px"], 3)} for m in METHODS}
            for kind in kinds}


def catalog_outputs(dataset: Path, config: StudyConfig, out: Path, progress: bool = True) -> dict:
    """The catalog study on ``dataset``: ``summary.csv``, two figures and the headline figures."""
    test, errors, rows = run_study(dataset, config, progress)
    write_csv(out / "summary.csv", rows, SUMMARY_COLUMNS)
    camera = StoredDataset.open(dataset).camera()
    urad_per_px = 1e6 * camera.pixel_pitch_m / camera.focal_length_m
    plot_study(rows, "kind_bin", out / "error_by_bin.png", f"COI bearing error by phase bin ({dataset.name}, test)",
               urad_per_px)
    plot_study(rows, "kind_extent", out / "error_by_extent.png",
               f"COI bearing error by apparent extent, px ({dataset.name}, test)", urad_per_px)
    return {"dataset": str(dataset), "test_measurements": len(test), "by_kind": _headline(rows)}


def run_coi_bias(cfg: dict, out: Path) -> dict:
    """``scripts/coi_bias.py``: the analytic curves, the primitive tables and (``catalog_study``) the catalog
    study into ``out``; returns the report also written to ``out/report.json``."""
    check_types(cfg, {"catalog_study": bool, "progress": bool})
    study = build(StudyConfig, cfg["study"], "study")
    check = build(RenderCheckConfig, cfg["analytic"]["render_check"], "analytic.render_check")
    tables = build(PrimitiveTableConfig, cfg["analytic"]["primitives"], "analytic.primitives")
    spec = dataset_spec(cfg) if cfg["catalog_study"] else None  # a config typo fails before any work
    if spec is not None:
        unknown = sorted(set(study.sensors) - {s.name for s in spec.sensors})
        require(not unknown, f"study.sensors: {unknown} are not sensor settings of the dataset "
                f"({[s.name for s in spec.sensors]})")
    report = {"analytic": analytic_outputs(out, check), "primitives": primitive_outputs(out, tables, cfg["progress"])}
    if spec is not None:
        report["catalog"] = catalog_outputs(ensure_dataset(spec, cfg["progress"]), study, out, cfg["progress"])
    write_json(out / "report.json", report)
    return report


register_defaults("coi_bias", {"study": defaults_of(StudyConfig()), "analytic": {
    "render_check": defaults_of(RenderCheckConfig()), "primitives": defaults_of(PrimitiveTableConfig())}})
