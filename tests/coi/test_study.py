"""The catalog COI study on a tiny rendered dataset, and scripts/coi_bias.py end to end."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from prlearn.coi.study import METHODS, StudyConfig, run_study
from prlearn.errors import PrlearnError
from prlearn.render import render_dataset
from prlearn.tasks.coi_bias import run_coi_bias
from tests.composed import composed

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def study(tmp_path_factory, variant):
    from prlearn.geometry.camera import PinholeCamera
    from prlearn.render.spec import DatasetSpec

    spec = DatasetSpec(name="coi", root=tmp_path_factory.mktemp("coi") / "renders", objects=("voyager", "bennu"),
                       images_per_object_per_bin=12, split_fractions=(0.5, 0.25, 0.25), extent_px=(16.0, 28.0),
                       camera=PinholeCamera(width=40, height=40), spp=8, variant=variant, batch_size=40)
    render_dataset(spec, progress=False)
    return run_study(spec.path, StudyConfig(attitude_neighbours=2), progress=False)


def test_sphere_correction_removes_most_of_the_asteroid_bias(study):
    test, errors, _ = study
    asteroid = test["kind"] == "asteroid"
    raw, fixed = errors["raw"]["px"][asteroid].mean(), errors["sphere"]["px"][asteroid].mean()
    assert raw > 1.0 and fixed < 0.5 * raw
    assert np.all(errors["raw"]["along_px"][asteroid & (test["phase_deg"] > 60)] > 0)  # pulled toward the sun


def test_summary_covers_every_group_and_method(study):
    test, errors, rows = study
    assert set(errors) == set(METHODS)
    assert {r["group"] for r in rows} == {"kind", "kind_bin", "kind_extent", "kind_sensor", "object"}
    kind_rows = [r for r in rows if r["group"] == "kind" and r["method"] == "raw"]
    assert sum(r["n"] for r in kind_rows) == len(test)
    first = rows[0]
    assert first["mean_urad"] == pytest.approx(first["mean_px"] * 100, rel=0.05)  # 10 um / 0.1 m = 100 urad/px


def _tiny(tmp_path) -> list[str]:
    variant = os.environ.get("PRLEARN_TEST_VARIANT")
    extra = [f"render.variant={variant}", f"analytic.render_check.variant={variant}"] if variant else []
    return ["dataset.name=coi", "dataset.objects=[bennu,voyager]", "dataset.images_per_object_per_bin=8",
            "camera.width=32", "camera.height=32", "dataset.extent_px=[12,24]", "render.spp=4",
            "analytic.render_check.size_px=40", "analytic.render_check.spp=8", "analytic.primitives.n_attitudes=6",
            "analytic.primitives.resolution=24", "analytic.primitives.phase_step_deg=45", "progress=false",
            f"paths.renders={tmp_path}/renders", f"paths.outputs={tmp_path}/outputs", *extra]


def _script(tmp_path, *overrides):
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "coi_bias.py"), *_tiny(tmp_path),
                           f"hydra.run.dir={tmp_path}/run", *overrides],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)


def test_coi_bias_script_writes_tables_figures_and_report(tmp_path):
    result = _script(tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    run = tmp_path / "run"
    for name in ("sphere_offsets.png", "perspective_error.png", "primitive_offsets.png", "error_by_bin.png",
                 "error_by_extent.png", "summary.csv", "render_check.csv", "sphere_offsets.csv"):
        assert (run / name).stat().st_size > 100, name
    assert len(list((run / "tables").glob("*.npz"))) == 9
    report = json.loads((run / "report.json").read_text())
    assert set(report["catalog"]["by_kind"]) == {"asteroid", "satellite"}
    assert report["analytic"]["offsets_at"]["lambert"]["90"] == pytest.approx(3 * np.pi / 16)
    assert "asteroid: raw" in result.stdout


@pytest.mark.parametrize("override, message", [
    ("+study.colour=red", "study: unknown key(s) ['colour']"),
    ("dataset.images_per_object_per_bin=0", "dataset.images_per_object_per_bin: must be >= 1"),
])
def test_bad_config_is_one_line_before_any_work(tmp_path, override, message):
    out = tmp_path / "run"
    out.mkdir()
    with pytest.raises(PrlearnError) as info:
        run_coi_bias(composed("coi_bias", *_tiny(tmp_path), override), out)
    assert str(info.value).startswith(message) and "\n" not in str(info.value)
    assert not (out / "sphere_offsets.png").exists()
