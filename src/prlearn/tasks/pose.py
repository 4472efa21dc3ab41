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
from prlearn.schema import build, defaults_of
from prlearn.tasks import register_defaults


def _models(names: list, target, geometry, harris: dict) -> list[KeyFeatureModel]:
    builtin = [n for n in names if n in MODELS]
    files = [n for n in names if n not in MODELS]
    models = build_models(builtin, target.mesh.vertices, target.mesh.faces, geometry, harris["radius_m"],
                          harris["threshold"]) if builtin else []
    return models + [KeyFeatureModel.load(Path(f)) for f in files]


def run_pose(cfg: dict, out: Path) -> dict:
    """Track every key-feature model of ``cfg['models']`` through the tests of ``cfg['tests']``; returns the report."""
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
