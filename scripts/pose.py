"""Monocular pose tracking with sparse 3D key-feature models (seed 001): ``python scripts/pose.py``.

Renders both tests into the Hydra run folder (``approach/`` and ``flyaround/``: 16-bit frames
and ``poses.csv``; reused when present, so ``hydra.run.dir=RUN`` resumes), tracks every
key-feature model and writes ``frames.csv`` (per-frame errors, matches, timings),
``summary.csv`` and ``summary.md`` (the seed's Table 2), one error plot per model and test,
the models as ``model_<name>.csv`` and ``report.json``. Full size:
``python scripts/pose.py camera.render_width=2048``.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.config import build
from prlearn.errors import require
from prlearn.pose.experiment import run_experiment
from prlearn.pose.features import FeatureConfig
from prlearn.pose.keyfeatures import MODELS, KeyFeatureModel, build_models
from prlearn.pose.scenario import TESTS, CameraConfig, ScenarioConfig
from prlearn.pose.target import deos_like_target, load_target
from prlearn.pose.tracker import TrackerConfig


def _models(names: list, target, geometry, harris: dict) -> list[KeyFeatureModel]:
    builtin = [n for n in names if n in MODELS]
    files = [n for n in names if n not in MODELS]
    models = build_models(builtin, target.mesh.vertices, target.mesh.faces, geometry, harris["radius_m"],
                          harris["threshold"]) if builtin else []
    return models + [KeyFeatureModel.load(Path(f)) for f in files]


@hydra.main(version_base="1.3", config_path="../conf", config_name="pose")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    c = plain(cfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    camera = build(CameraConfig, c["camera"], "camera").camera()
    tests = list(c["tests"])
    require(tests and set(tests) <= set(TESTS), f"tests: must be a non-empty subset of {list(TESTS)}, got {tests}")
    scenarios = [build(ScenarioConfig, {**c["scenario"], "test": t}, "scenario") for t in tests]
    tracker = build(TrackerConfig, c["tracker"], "tracker")
    features = build(FeatureConfig, c["features"], "features")
    t = c["target"]
    if t["path"] is None:
        target, geometry = deos_like_target(t["max_edge_m"])
    else:
        target, geometry = load_target(Path(t["path"]), t["scale"]), None
    models = _models(list(c["models"]), target, geometry, c["harris"])
    report = run_experiment(target, models, scenarios, camera, out, tracker, features, c["render"]["spp"],
                            c["render"]["variant"], c["progress"])
    print(report["table"])
    for s in report["summary"]:
        if s["test"] == "total":
            print(f"{s['model']}: features {s['features_ms']:.0f} ms, matching {s['matching_ms']:.1f} ms, "
                  f"PnP {s['pnp_ms']:.1f} ms per frame")
    print(f"results in {out}")


if __name__ == "__main__":
    main()
