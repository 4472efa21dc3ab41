"""What ``scripts/pose.py`` does: render seed 001's tests, build the key-feature models and track them."""

from __future__ import annotations

from pathlib import Path

from prlearn.errors import require
from prlearn.pose.experiment import run_experiment
from prlearn.pose.features import FeatureConfig
from prlearn.pose.keyfeatures import MODELS, KeyFeatureModel, build_models
from prlearn.pose.scenario import TESTS, CameraConfig, ScenarioConfig
from prlearn.pose.target import deos_like_target, load_target
from prlearn.pose.tracker import TrackerConfig
from prlearn.render.variant import resolve_variant
from prlearn.schema import build, check_types, defaults_of
from prlearn.tasks import register_defaults


def _models(names: list, target, geometry, harris: dict) -> list[KeyFeatureModel]:
    builtin = [n for n in names if n in MODELS]
    files = [n for n in names if n not in MODELS]
    models = build_models(builtin, target.mesh.vertices, target.mesh.faces, geometry, harris["radius_m"],
                          harris["threshold"]) if builtin else []
    return models + [KeyFeatureModel.load(Path(f)) for f in files]


def _check_settings(cfg: dict) -> None:
    """The target, Harris and render settings and the script's flags, before any mesh is built or frame rendered."""
    check_types(cfg, {"tests": list[str], "models": list[str], "progress": bool})
    missing = [m for m in cfg["models"] if m not in MODELS and not Path(m).is_file()]
    require(not missing, f"models: {missing} are neither built-in models {list(MODELS)} nor keypoint files (CSV/PLY)")
    t, harris, render = cfg["target"], cfg["harris"], cfg["render"]
    check_types(t, {"path": str | None, "scale": float, "max_edge_m": float}, "target.")
    check_types(harris, {"radius_m": float, "threshold": float}, "harris.")
    check_types(render, {"spp": int, "variant": str}, "render.")
    for where, value in (("target.scale", t["scale"]), ("target.max_edge_m", t["max_edge_m"]),
                         ("harris.radius_m", harris["radius_m"]), ("harris.threshold", harris["threshold"]),
                         ("render.spp", render["spp"])):
        require(value > 0, f"{where}: must be > 0, got {value}")
    resolve_variant(render["variant"])


def run_pose(cfg: dict, out: Path) -> dict:
    """Track every key-feature model of ``cfg['models']`` through the tests of ``cfg['tests']``; returns the report."""
    _check_settings(cfg)
    camera = build(CameraConfig, cfg["camera"], "camera").camera()
    tests = list(cfg["tests"])
    require(tests and set(tests) <= set(TESTS), f"tests: must be a non-empty subset of {list(TESTS)}, got {tests}")
    scenarios = [build(ScenarioConfig, {**cfg["scenario"], "test": t}, "scenario") for t in tests]
    tracker = build(TrackerConfig, cfg["tracker"], "tracker")
    features = build(FeatureConfig, cfg["features"], "features")
    t = cfg["target"]
    if t["path"] is None:
        target, geometry = deos_like_target(t["max_edge_m"])
    else:
        target, geometry = load_target(Path(t["path"]), t["scale"]), None
    models = _models(list(cfg["models"]), target, geometry, cfg["harris"])
    report = run_experiment(target, models, scenarios, camera, out, tracker, features, cfg["render"]["spp"],
                            cfg["render"]["variant"], cfg["progress"])
    return report


register_defaults("pose", {"camera": defaults_of(CameraConfig()), "scenario": defaults_of(ScenarioConfig(), drop=("test",)),
                          "tracker": defaults_of(TrackerConfig()), "features": defaults_of(FeatureConfig())})
