"""Lightning DDP on CPU (two gloo processes) through ``scripts/train.py``: it trains, checkpoints, resumes
from a checkpoint, evaluates; rank 0 alone prints; with the streaming source, each rank draws its own views."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
DDP = ["experiment=smoke", "trainer.strategy=ddp", "trainer.devices=2", "progress=false"]
#: What Lightning prints once for each Trainer it builds (one per bin trained), not once per rank.
PER_TRAINER = ("GPU available", "TPU available", "💡 Tip", "Loading `train_dataloader`", "`Trainer.fit` stopped",
               "Restor")


def _script(name: str, cwd: Path, *args: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}  # the recorder callback lives in tests/
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / f"{name}.py"), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout + done.stderr


def _repeated_lines(output: str, bins_trained: int) -> dict[str, int]:
    """Lines printed more often than once per event (Lightning's per-Trainer lines: once per bin trained)."""
    counts = Counter(line for line in output.splitlines() if line.strip() and set(line) != {"-"})
    return {line: n for line, n in counts.items()
            if n > (bins_trained if line.lstrip().startswith(PER_TRAINER) else 1)}


def _state(run: Path, k: int) -> dict:
    return torch.load(run / f"bin{k}" / "checkpoints" / "best.ckpt", map_location="cpu", weights_only=False)["state_dict"]


@pytest.mark.slow  # five bins trained twice by two processes: 1.5 min on 2 cores (the ranks' disjoint views stay fast)
def test_ddp_trains_resumes_from_its_checkpoint_and_evaluates_printing_each_line_once(tmp_path):
    run = tmp_path / "run"
    args = [*DDP, f"paths.renders={tmp_path}/renders", f"hydra.run.dir={run}"]
    first = _script("train", tmp_path, *args, "bin=0")
    assert "GLOBAL_RANK: 0" in first and "GLOBAL_RANK: 1" not in first  # rank 1 ran, silently
    assert first.count("bin 0: val accuracy") == 1 and first.count("run folder:") == 1
    assert not _repeated_lines(first, 1)
    trained = _state(run, 0)
    metrics = json.loads((run / "bin0" / "done.json").read_text())
    (run / "bin0" / "done.json").unlink()  # bin 0 now resumes from its last.ckpt (at its final epoch)

    second = _script("train", tmp_path, *args)
    assert "Restoring states from the checkpoint path" in second
    assert all(second.count(f"bin {k}: val accuracy") == 1 for k in range(5))
    assert not _repeated_lines(second, 5)
    assert all(torch.equal(trained[k], v) for k, v in _state(run, 0).items())  # resumed, not retrained
    assert json.loads((run / "bin0" / "done.json").read_text())["val_acc"] == metrics["val_acc"]
    assert not list(run.glob("bin*/checkpoints/*-v1.ckpt"))  # one checkpoint of each kind, not one per rank

    _script("evaluate", tmp_path, f"run_dir={run}", "progress=false")
    report = json.loads((run / "eval" / "report.json").read_text())
    assert report["accuracy"] > 2.0 / 6  # chance is 1/6


def test_ddp_ranks_draw_disjoint_streamed_views(tmp_path):
    record = tmp_path / "batches"
    _script("train", tmp_path, *DDP, "data.source=stream", "bin=0", "trainer.max_epochs=2",
            f"paths.renders={tmp_path}/renders", f"hydra.run.dir={tmp_path}/run",
            "+callbacks.recorder._target_=tests.scale.recorder.BatchRecorder", f"+callbacks.recorder.folder={record}")
    drawn = {r: (record / f"rank{r}.txt").read_text().split("\n")[:-1] for r in range(2)}
    per_epoch = 12 // 2  # the smoke stream's 12 batches an epoch, split between two ranks
    assert all(len(lines) == 2 * per_epoch for lines in drawn.values())
    assert not set(drawn[0]) & set(drawn[1])  # no batch drawn by both ranks
    assert len(set(drawn[0]) | set(drawn[1])) == 2 * 12  # and none twice: every epoch new views


def test_overwrite_is_refused_when_every_rank_starts_at_once(tmp_path, monkeypatch):
    from prlearn.errors import PrlearnError
    from prlearn.tasks.learning import run_train
    from tests.composed import composed

    monkeypatch.setenv("SLURM_NTASKS", "4")
    cfg = composed("train", "experiment=smoke", "overwrite=true", f"paths.renders={tmp_path}/renders")
    with pytest.raises(PrlearnError, match=r"^overwrite: not in a job whose ranks start together"):
        run_train(cfg, tmp_path / "run")
    assert not (tmp_path / "renders").exists()



def test_a_waiting_rank_takes_a_finished_dataset_and_refuses_another_config(tiny_spec, dataset):
    from dataclasses import replace

    from prlearn.errors import PrlearnError
    from prlearn.render.dataset import wait_for_dataset

    assert wait_for_dataset(tiny_spec(), poll_s=0.01, timeout_s=1) == dataset
    with pytest.raises(PrlearnError, match="rendered with a different config"):
        wait_for_dataset(replace(tiny_spec(), seed=99), poll_s=0.01, timeout_s=1)
    with pytest.raises(PrlearnError, match=r"^dataset.name: .* was not finished by rank 0 within"):
        wait_for_dataset(tiny_spec(name="never"), poll_s=0.01, timeout_s=0.05)
