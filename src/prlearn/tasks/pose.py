"""What ``scripts/pose.py`` does: render seed 001's tests, build the key-feature models and track them."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from prlearn.catalog import CatalogObject, load_catalog, select_objects
from prlearn.errors import require
from prlearn.keypoints.harris import harris_radius
from prlearn.pose.appearance import AppearanceConfig
from prlearn.pose.detectability import DetectabilityConfig, detectable, detections, reduced_model
from prlearn.pose.experiment import run_experiment
from prlearn.pose.features import FeatureConfig
from prlearn.pose.keyfeatures import MODELS, SEED_HARRIS_RADIUS_M, KeyFeatureModel, build_models
from prlearn.pose.scenario import FRAME_SENSOR, TESTS, CameraConfig, ScenarioConfig, range_span
from prlearn.pose.target import TargetGeometry, catalog_target, deos_like_target
from prlearn.pose.tracker import TrackerConfig, Visibility
from prlearn.render.scene import object_scene
from prlearn.render.variant import resolve_variant, use_variant
from prlearn.schema import build, check_types, defaults_of
from prlearn.tasks import register_defaults

log = logging.getLogger(__name__)


def _models(names: list, target, geometry, harris: dict) -> list[KeyFeatureModel]:
    builtin = [n for n in names if n in MODELS]
    files = [n for n in names if n not in MODELS]
    v, f = target.mesh.vertices, target.mesh.faces
    radius = harris["radius_m"]
    if radius is None:  # the seed's radius belongs to the seed's target; any other is sized by its own surface
        radius = SEED_HARRIS_RADIUS_M if geometry is not None else harris_radius(v, f, None, harris["radius_fraction"])
    models = build_models(builtin, v, f, geometry, radius, harris["threshold"]) if builtin else []
    return models + [KeyFeatureModel.load(Path(file)) for file in files]


def _detectable(models: list[KeyFeatureModel], target, camera, mission: list[ScenarioConfig], tracker: TrackerConfig,
                features: FeatureConfig, config: DetectabilityConfig, cfg: dict) -> list[KeyFeatureModel]:
    """The models named in ``detectability.models`` reduced to the points the detector finds on renders of the target
    over the ranges of the ``mission`` (both tests, whichever are tracked: a model is built once for the mission,
    :mod:`prlearn.pose.detectability`); the others as they are."""
    if config.min_rate is None or not set(config.models) & {m.name for m in models}:
        return models
    variant = use_variant(cfg["render"]["variant"])
    visibility = Visibility(object_scene(target), tracker.occlusion_tolerance_m)
    out = []
    for model in models:
        if model.name in config.models:
            found = detections(model.points, target, camera, visibility, FRAME_SENSOR, features, config,
                               range_span(mission), tracker.gate_px, cfg["render"]["spp"], variant, cfg["progress"])
            reduced, rate = reduced_model(model, found, config)
            per_view = float(np.median(found.found_per_view(detectable(found.rates, rate))))
            log.info("detectability: %s keeps %d of %d points (found in >= %.0f %% of the views that see them; "
                     "a median %.0f found per view)", model.name, len(reduced.points), len(model.points), 100 * rate,
                     per_view)
            if per_view < tracker.min_matches:
                log.warning("detectability: the detector finds a median %.0f of %s's points a view within %.1f px of "
                            "their projections, fewer than tracker.min_matches (%d): its matches rest on the wider "
                            "gate (tracker.gate_px) alone", per_view, model.name, config.radius(tracker.gate_px),
                            tracker.min_matches)
            model = reduced
        out.append(model)
    return out


def _target(t: dict, catalog_path: str | None) -> tuple[CatalogObject, TargetGeometry | None]:
    """The mock-up with its construction points, or the catalog object ``target.object`` (built-in or user)."""
    if t["object"] is None:
        require(catalog_path is None, f"catalog.path: {catalog_path} is given but target.object is null (the mock-up):"
                " name the catalog object to track")
        return deos_like_target(t["max_edge_m"])
    obj = select_objects(load_catalog(catalog_path), [t["object"]], "target.object")[0]
    return catalog_target(obj, t["max_edge_fraction"]), None


def _check_settings(cfg: dict) -> None:
    """The target, Harris and render settings and the script's flags, before any mesh is built or frame rendered."""
    check_types(cfg, {"tests": list[str], "models": list[str], "progress": bool})
    missing = [m for m in cfg["models"] if m not in MODELS and not Path(m).is_file()]
    require(not missing, f"models: {missing} are neither built-in models {list(MODELS)} nor keypoint files (CSV/PLY)")
    t, harris, render = cfg["target"], cfg["harris"], cfg["render"]
    check_types(t, {"object": str | None, "max_edge_m": float, "max_edge_fraction": float}, "target.")
    check_types(harris, {"radius_m": float | None, "radius_fraction": float, "threshold": float}, "harris.")
    check_types(render, {"spp": int, "variant": str}, "render.")
    lengths = [("harris.radius_m", harris["radius_m"])] if harris["radius_m"] is not None else []
    for where, value in (("target.max_edge_m", t["max_edge_m"]), ("target.max_edge_fraction", t["max_edge_fraction"]),
                         *lengths,
                         ("harris.radius_fraction", harris["radius_fraction"]),
                         ("harris.threshold", harris["threshold"]), ("render.spp", render["spp"])):
        require(value > 0, f"{where}: must be > 0, got {value}")
    resolve_variant(render["variant"])


def run_pose(cfg: dict, out: Path) -> dict:
    """Track every key-feature model of ``cfg['models']`` through the tests of ``cfg['tests']``; returns the report."""
    _check_settings(cfg)
    camera = build(CameraConfig, cfg["camera"], "camera").camera()
    tests = list(cfg["tests"])
    require(tests and set(tests) <= set(TESTS), f"tests: must be a non-empty subset of {list(TESTS)}, got {tests}")
    mission = {t: build(ScenarioConfig, {**cfg["scenario"], "test": t}, "scenario") for t in TESTS}
    scenarios = [mission[t] for t in tests]
    tracker = build(TrackerConfig, cfg["tracker"], "tracker")
    features = build(FeatureConfig, cfg["features"], "features")
    appearance = build(AppearanceConfig, cfg["appearance"], "appearance")
    detectability = build(DetectabilityConfig, cfg["detectability"], "detectability")
    known = set(MODELS) | {Path(m).stem for m in cfg["models"]}
    unknown = sorted(set(detectability.models) - known)
    require(not unknown, f"detectability.models: {unknown} are not key-feature models; known: {sorted(known)}")
    target, geometry = _target(cfg["target"], cfg["catalog"]["path"])
    for scenario in scenarios:
        scenario.check_clearance(target.bounding_radius_m, target.name)
    models = _models(list(cfg["models"]), target, geometry, cfg["harris"])
    models = _detectable(models, target, camera, list(mission.values()), tracker, features, detectability, cfg)
    report = run_experiment(target, models, scenarios, camera, out, tracker, features, cfg["render"]["spp"],
                            cfg["render"]["variant"], cfg["progress"], appearance)
    return report


register_defaults("pose", {"camera": defaults_of(CameraConfig()), "scenario": defaults_of(ScenarioConfig(), drop=("test",)),
                          "tracker": defaults_of(TrackerConfig()), "features": defaults_of(FeatureConfig()),
                          "appearance": defaults_of(AppearanceConfig()),
                          "detectability": defaults_of(DetectabilityConfig())})
