"""Render shards through Hydra's launcher plugins (the ``cluster`` extra): two shards in parallel, merged
automatically, give the same bytes as the unsharded render. Skipped when the extra is not installed."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from prlearn.tasks.render import run_render
from tests.composed import composed

ROOT = Path(__file__).resolve().parents[2]
RENDER = ["dataset.name=sharded", "dataset.objects=[cassini,bennu,dawn]", "dataset.images_per_object_per_bin=8",
          "camera.width=32", "camera.height=32", "dataset.extent_px=[8,24]", "render.spp=4", "render.batch_size=16",
          "progress=false"]
LAUNCHERS = {"joblib": "hydra_plugins.hydra_joblib_launcher", "submitit_local": "hydra_plugins.hydra_submitit_launcher"}


def _tree(root: Path) -> dict[Path, bytes]:
    return {p.relative_to(root): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file() and (p.suffix == ".png" or p.name == "manifest.csv")}


@pytest.fixture(scope="module")
def unsharded(tmp_path_factory) -> dict[Path, bytes]:
    renders = tmp_path_factory.mktemp("unsharded")
    report, _ = run_render(composed("render", *RENDER, f"paths.renders={renders}"))
    assert report.complete
    return _tree(renders / "sharded")


#: submitit's local launcher goes the same way as joblib's through the config; the slow run checks it too.
@pytest.mark.parametrize("launcher", [pytest.param(n, marks=pytest.mark.slow) if n == "submitit_local" else n
                                      for n in sorted(LAUNCHERS)])
def test_two_shards_through_a_launcher_give_the_unsharded_bytes(tmp_path, unsharded, launcher):
    if importlib.util.find_spec(LAUNCHERS[launcher]) is None:
        pytest.skip(f"hydra/launcher={launcher} needs the cluster extra: pip install -e '.[cluster]'")
    renders = tmp_path / "renders"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), "-m", *RENDER,
                           f"paths.renders={renders}", "shard=range(2)", "num_shards=2", "threads=1",
                           f"hydra/launcher={launcher}"], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert (renders / "sharded" / "manifest.csv").is_file()  # the last shard merged it: no extra command
    assert _tree(renders / "sharded") == unsharded
    shard_folders = sorted(p.name for p in (tmp_path / "outputs").glob("render-multirun/*/shard*"))
    assert shard_folders == ["shard0", "shard1"]


def test_render_threads_follow_the_config_and_a_bad_count_is_one_line():
    import drjit as dr

    from prlearn.errors import PrlearnError
    from prlearn.tasks.render import set_render_threads

    try:
        set_render_threads(1)
        assert dr.thread_count() == 1
        set_render_threads(None)
        assert dr.thread_count() == len(os.sched_getaffinity(0))
    finally:
        set_render_threads(None)
    with pytest.raises(PrlearnError, match=r"^threads: must be >= 1"):
        set_render_threads(0)


def test_the_slurm_launcher_config_composes_over_the_plugin_with_its_own_defaults():
    if importlib.util.find_spec(LAUNCHERS["submitit_local"]) is None:
        pytest.skip("hydra/launcher=slurm needs the cluster extra: pip install -e '.[cluster]'")
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("render", overrides=["hydra/launcher=slurm", "hydra.launcher.partition=gpu"],
                      return_hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("submitit_launcher.SlurmLauncher") and launcher.partition == "gpu"
    assert launcher.max_num_timeout == 3 and launcher.timeout_min == 240 and launcher.cpus_per_task == 8  # ours
