"""``kill -9`` of the real scripts at several points, then the same command again: the result is byte-identical
to an uninterrupted run (render: every image and the manifest; training: the weights and metrics.csv).
Slow (each case starts the scripts several times): run with ``-m slow``."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _start(script: str, cwd: Path, *args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.Popen([sys.executable, str(ROOT / "scripts" / f"{script}.py"), *args, "progress=false"],
                            cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _run(script: str, cwd: Path, *args: str) -> None:
    process = _start(script, cwd, *args)
    _, err = process.communicate(timeout=900)
    assert process.returncode == 0, err[-2000:]


def _kill_when(process: subprocess.Popen, ready, timeout: float = 600) -> None:
    """``kill -9`` the process as soon as ``ready()`` holds (or let it finish)."""
    start = time.monotonic()
    while process.poll() is None and time.monotonic() - start < timeout:
        if ready():
            os.kill(process.pid, signal.SIGKILL)
            break
        time.sleep(0.05)
    process.wait()


def _tree(root: Path) -> dict[Path, bytes]:
    return {p.relative_to(root): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file() and (p.suffix == ".png" or p.name == "manifest.csv")}


RENDER = ["dataset.name=killed", "dataset.objects=[cassini,bennu,dawn]", "dataset.images_per_object_per_bin=12",
          "camera.width=32", "camera.height=32", "dataset.extent_px=[8,24]", "render.spp=4", "render.batch_size=16"]


@pytest.fixture(scope="module")
def uninterrupted_render(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("render_whole")
    _run("render", tmp, *RENDER, f"paths.renders={tmp}/renders")
    return _tree(tmp / "renders" / "killed")


@pytest.mark.parametrize("parts_done", [0, 1, 4, 9])
def test_render_killed_after_n_chunks_resumes_to_the_uninterrupted_bytes(tmp_path, uninterrupted_render, parts_done):
    renders = tmp_path / "renders"
    parts = renders / "killed" / "parts"
    process = _start("render", tmp_path, *RENDER, f"paths.renders={renders}")
    _kill_when(process, lambda: parts.is_dir() and len(list(parts.glob("chunk_*.csv"))) >= parts_done
               and (parts_done or any((renders / "killed").rglob("*.png"))))
    _run("render", tmp_path, *RENDER, f"paths.renders={renders}")
    assert _tree(renders / "killed") == uninterrupted_render


def test_two_concurrent_shards_merge_to_the_unsharded_bytes(tmp_path, uninterrupted_render):
    renders = tmp_path / "renders"
    shards = [_start("render", tmp_path, *RENDER, f"paths.renders={renders}", f"shard={k}", "num_shards=2")
              for k in range(2)]
    for process in shards:
        _, err = process.communicate(timeout=900)
        assert process.returncode == 0, err[-2000:]
    assert _tree(renders / "killed") == uninterrupted_render


TRAIN = ["experiment=smoke"]  # the whole smoke experiment: five bins, warm-started, 8 epochs each
BINS = range(5)


def _weights(run: Path, k: int) -> dict:
    path = run / f"bin{k}" / "checkpoints" / "best.ckpt"
    return torch.load(path, map_location="cpu", weights_only=False)["state_dict"]


def _metrics(run: Path, k: int) -> list[dict]:
    with open(run / f"bin{k}" / "logs" / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def uninterrupted_training(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("train_whole")
    _run("train", tmp, *TRAIN, f"paths.renders={tmp}/renders", f"hydra.run.dir={tmp}/run")
    return tmp


@pytest.mark.parametrize("bin_index, epochs_done", [(0, 2), (2, 5)])
def test_training_killed_mid_run_resumes_to_the_uninterrupted_weights_and_metrics(tmp_path, uninterrupted_training,
                                                                                  bin_index, epochs_done):
    import shutil

    shutil.copytree(uninterrupted_training / "renders", tmp_path / "renders")  # the datasets are not what is tested
    run = tmp_path / "run"
    args = [*TRAIN, f"paths.renders={tmp_path}/renders", f"hydra.run.dir={run}"]

    def trained_epochs() -> int:
        try:
            return sum(1 for r in _metrics(run, bin_index) if r.get("train_acc"))
        except (OSError, KeyError):
            return 0
    process = _start("train", tmp_path, *args)
    _kill_when(process, lambda: trained_epochs() >= epochs_done)
    assert not (run / f"bin{bin_index}" / "done.json").exists()
    _run("train", tmp_path, *args)
    for k in BINS:
        whole, resumed = _weights(uninterrupted_training / "run", k), _weights(run, k)
        assert all(torch.equal(whole[key], resumed[key]) for key in whole), k
        assert _metrics(run, k) == _metrics(uninterrupted_training / "run", k), k
