"""The repeatability study: zero noise repeats exactly, noise lowers it, and scripts/repeatability.py end to end."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.keypoints.study import RepeatabilityConfig, median_table, study_mesh, study_meshes

ROOT = Path(__file__).resolve().parents[2]
SMALL = dict(meshes=("fuse",), operators=("cotangent", "mesh"), levels=(0.0, 0.5), vertex_levels=(0.0, 0.2),
             trials=1, max_edge_fraction=0.12)


@pytest.fixture(scope="module")
def rows():
    config = RepeatabilityConfig(**SMALL)
    mesh = study_meshes(config)[0]
    return study_mesh(mesh, config, np.random.default_rng(0))


def test_zero_noise_repeats_every_detector_exactly(rows):
    clean = [r for r in rows if r["level"] == 0.0]
    assert {r["detector"] for r in clean} == {"dog_cotangent", "dog_mesh", "harris3d", "harris3d_mesh"}
    for r in clean:
        assert r["relative"] == 1.0 and r["scale"] == pytest.approx(1.0), r


def test_noise_lowers_repeatability_and_the_mesh_lbo_repeats_best(rows):
    table = {(t["detector"], t["experiment"], t["level"]): t for t in median_table(rows)}
    noisy = [("dog_cotangent", "signal", 0.5), ("dog_cotangent", "vertex", 0.2), ("dog_mesh", "signal", 0.5),
             ("dog_mesh", "vertex", 0.2), ("harris3d_mesh", "vertex", 0.2)]  # Harris3D ignores the signal
    for key in noisy:
        assert table[key]["median_relative"] < 0.9, key
    for experiment, level in (("signal", 0.5), ("vertex", 0.2)):  # the seed's ranking of the DoG operators
        assert (table["dog_mesh", experiment, level]["median_relative"]
                > table["dog_cotangent", experiment, level]["median_relative"] + 0.2), experiment
    for key, t in table.items():
        counts = [r["model_count"] for r in rows if (r["detector"], r["experiment"], r["level"]) == key
                  and r["threshold"] == t["threshold"]]
        assert t["n"] == len(counts) and t["median_model_count"] == np.median(counts)


def test_unknown_mesh_and_operator_are_errors():
    with pytest.raises(PrlearnError, match="unknown mesh 'tardis'"):
        study_meshes(RepeatabilityConfig(meshes=("tardis",)))
    with pytest.raises(PrlearnError, match="study.operators"):
        RepeatabilityConfig(operators=("fem",))


def test_repeatability_script_writes_tables_figures_and_picture(tmp_path):
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    variant = os.environ.get("PRLEARN_TEST_VARIANT")
    args = ["study.meshes=[fuse]", "study.operators=[cotangent]", "study.levels=[0.2]", "study.vertex_levels=[0.05]",
            "study.trials=1", "study.max_edge_fraction=0.12", "picture.mesh=fuse", "picture.operator=cotangent",
            "picture.size_px=64", "picture.spp=2", "progress=false", f"hydra.run.dir={tmp_path}/run",
            *([f"picture.variant={variant}"] if variant else [])]
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "repeatability.py"), *args],
                            capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    run = tmp_path / "run"
    for name in ("results.csv", "median.csv", "repeatability_half_scale.png", "repeatability_edges.png",
                 "keypoints.png", "keypoints.ply"):
        assert (run / name).stat().st_size > 100, name
    report = json.loads((run / "report.json").read_text())
    assert report["picture"]["mesh"] == "fuse" and report["picture"]["keypoints"] > 0
    assert "signal noise, dog_cotangent" in result.stdout
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "repeatability.py"), "study.trials=0",
                          f"hydra.run.dir={tmp_path}/bad"], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert bad.returncode == 2 and bad.stderr.strip().splitlines()[-1] == "error: study.trials: must be >= 1"


def test_a_missing_bunny_is_reported_with_how_to_get_it(monkeypatch, caplog):
    import prlearn.keypoints.study as study

    monkeypatch.setattr(study, "bunny_path", lambda: None)
    config = RepeatabilityConfig(meshes=("bunny", "fuse"), max_edge_fraction=0.12)
    assert "pip install -e '.[meshlab]'" in study.unavailable_meshes(config)["bunny"]
    with caplog.at_level("WARNING"):
        assert [m.name for m in study_meshes(config)] == ["fuse"]
    assert "skipping the bunny" in caplog.text and "[meshlab]" in caplog.text
    assert study.unavailable_meshes(RepeatabilityConfig(meshes=("fuse",))) == {}
