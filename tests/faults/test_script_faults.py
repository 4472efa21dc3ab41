"""User mistakes through the scripts themselves: exit status 2, one ``error:`` line on stderr naming the key or
file, no traceback, and no folder left behind (no Hydra run folder, no mistyped run_dir created)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

CASES = [  # (script, arguments, what the error line starts with)
    ("render", ["render.spp=abc"], "error: render.spp: must be an integer"),
    ("render", ["dataset.name=../escape"], "error: dataset.name: '../escape' is not a usable folder name"),
    ("train", ["experiment=smoke", "seed=abc"], "error: seed: must be an integer"),
    ("evaluate", [], "error: run_dir: missing"),
    ("evaluate", ["run_dir=nonexistent/run"], "error: run_dir: nonexistent/run is not a training run"),
    ("export_onnx", ["run_dir=nonexistent/run"], "error: run_dir: nonexistent/run is not a training run"),
    ("coi_bias", ["study.threshold_sigma=abc"], "error: study.threshold_sigma: must be a number"),
    ("pose", ["target.max_edge_m=abc"], "error: target.max_edge_m: must be a number"),
    ("sfs", ["sfs.views=[0]"], "error: sfs.views"),
    ("repeatability", ["picture.mesh=nosuch"], "error: picture.mesh: unknown mesh"),
    ("graph_recognition", ["graph_recognition.trials=abc"], "error: graph_recognition.trials: must be an integer"),
    ("recognize", [], "error: run: missing"),
    ("recognize", ["run=nonexistent/run", "images=nonexistent"], "error: images: nonexistent is neither a folder nor a glob"),
    ("recognize", ["run=nonexistent/run", "images=*.png"], "error: images: no .png/.fits/.fit/.fts/.npy files in *.png"),
]


@pytest.mark.parametrize("script, args, start", CASES, ids=[f"{s}:{' '.join(a)}" for s, a, _ in CASES])
def test_a_user_mistake_through_a_script_is_one_line_and_leaves_nothing(tmp_path, script, args, start):
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / f"{script}.py"), *args], capture_output=True,
                            text=True, cwd=tmp_path, env=env, timeout=300)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr[-2000:]
    assert "Traceback" not in result.stderr and lines[-1].startswith(start), result.stderr[-2000:]
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == []  # nothing written where it ran
