"""Tasks that render or measure start without the learning layer: Lightning and its metrics cost seconds of import."""

import subprocess
import sys

import pytest

LEARNING = ("lightning", "torchmetrics")


@pytest.mark.parametrize("task", ["render", "coi_bias", "pose", "sfs", "repeatability", "graph_recognition", "meshes",
                                  "recognize"])
def test_a_task_that_trains_nothing_imports_no_lightning(task):
    code = f"import sys, prlearn.tasks.{task}; print(sorted(m for m in {LEARNING!r} if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == "[]"


def test_the_learning_tasks_register_their_groups():
    code = ("import prlearn.tasks.learning; from hydra.core.config_store import ConfigStore; "
            "repo = ConfigStore.instance().repo; print(sorted(g for g in ('model', 'optim', 'stream', 'tracks', 'camera')"
            " if g in repo))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == "['camera', 'model', 'optim', 'stream', 'tracks']"


def test_a_folder_that_is_not_a_run_fails_before_the_learning_layer_loads(tmp_path):
    """scripts/evaluate.py and export_onnx.py with a mistyped run_dir: the one-line error, with no torch loaded."""
    code = ("import sys\nfrom prlearn.errors import PrlearnError\n"
            "from prlearn.tasks.evaluation import run_evaluate, run_export\n"
            "for task in (run_evaluate, run_export):\n"
            f"    try:\n        task({str(tmp_path)!r})\n"
            "    except PrlearnError as exc:\n        print('is not a training run' in str(exc))\n"
            f"print(sorted(m for m in {(*LEARNING, 'torch')!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.split() == ["True", "True", "[]"]
