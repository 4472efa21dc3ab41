"""scripts/render.py end to end: Hydra overrides, outputs, and one-line errors with exit status 2."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from prlearn.errors import PrlearnError
from prlearn.tasks.render import run_render
from tests.composed import composed

ROOT = Path(__file__).resolve().parents[2]
TINY = ["dataset.objects=[dawn,eros]", "dataset.images_per_object_per_bin=2", "camera.width=24", "camera.height=24",
        "dataset.extent_px=[8,16]", "render.spp=2", "progress=false"]


def _run(tmp_path, *overrides):
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    variant = os.environ.get("PRLEARN_TEST_VARIANT")
    extra = [f"render.variant={variant}"] if variant else []
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), f"paths.renders={tmp_path}/renders",
                           f"paths.outputs={tmp_path}/outputs", *TINY, *extra, *overrides],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)


def test_render_script_writes_a_dataset(tmp_path):
    result = _run(tmp_path, "dataset.name=cli")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "renders" / "cli"
    assert (out / "manifest.csv").read_text().count("\n") == 1 + 2 * 5 * 2
    assert (out / "contact_sheet.png").stat().st_size > 1000
    assert "manifest:" in result.stdout


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    result = _run(tmp_path, "dataset.name=bad", "dataset.images_per_object_per_bin=0")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1].startswith("error: dataset.images_per_object_per_bin: must be >= 1")
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "renders" / "bad").exists()


@pytest.mark.parametrize("override, message", [
    ("dataset.objects=[bennu,tardis]", "dataset.objects: unknown object(s) ['tardis']"),
    ("dataset.extent_px=[30,10]", "dataset.extent_px: need 0 < min <= max"),
    ("bins.0.train_deg=[0,190]", "bins[0].train_deg must satisfy 0 <= min < max < 180 deg"),
    ("+dataset.colour=red", "dataset: unknown key(s) ['colour']"),
])
def test_bad_input_is_a_one_line_error_and_writes_nothing(tmp_path, override, message):
    cfg = composed("render", f"paths.renders={tmp_path}/renders", *TINY, "dataset.name=bad", override)
    with pytest.raises(PrlearnError) as info:
        run_render(cfg)
    assert str(info.value).startswith(message) and "\n" not in str(info.value)
    assert not (tmp_path / "renders" / "bad").exists()
