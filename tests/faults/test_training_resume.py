"""Training interrupted after an epoch and resumed gives the uninterrupted run's weights and metrics, bit for bit."""

from __future__ import annotations

import csv

import pytest
import torch

import prlearn.learn.training as training
from prlearn.learn.run import bin_dir, checkpoint_path
from prlearn.tasks.learning import run_train
from tests.faults.conftest import smoke_config


class Killed(Exception):
    """The injected fault: the process dies right after an epoch's resume checkpoint is on disk."""


def _dying_at(epoch: int, batch: int):
    """``resume_checkpoint`` whose callback kills the fit when it reaches ``batch`` of ``epoch``."""
    make = training.resume_checkpoint

    def resume_checkpoint(folder):
        callback = make(folder)

        def on_train_batch_start(trainer, pl_module, _batch, batch_idx):
            if (trainer.current_epoch, batch_idx) == (epoch, batch):
                raise Killed(f"killed at batch {batch} of epoch {epoch}")
        callback.on_train_batch_start = on_train_batch_start
        return callback
    return resume_checkpoint


def _weights(run, which="best"):
    return torch.load(checkpoint_path(run, 0, which), map_location="cpu", weights_only=False)["state_dict"]


def _metrics(run):
    with open(bin_dir(run, 0) / "logs" / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("epoch, batch", [(1, 0), (2, 7)])
def test_killed_and_resumed_training_matches_the_uninterrupted_run(smoke_renders, trained_bin0, tmp_path,
                                                                   monkeypatch, epoch, batch):
    run = tmp_path / "run"
    with monkeypatch.context() as patch:
        patch.setattr(training, "resume_checkpoint", _dying_at(epoch, batch))
        with pytest.raises(Killed):
            run_train(smoke_config(smoke_renders), run)
    assert not (bin_dir(run, 0) / "done.json").exists()
    run_train(smoke_config(smoke_renders), run)
    for which in ("best", "last"):
        whole, resumed = _weights(trained_bin0, which), _weights(run, which)
        assert whole.keys() == resumed.keys()
        assert all(torch.equal(whole[k], resumed[k]) for k in whole), which
    assert _metrics(run) == _metrics(trained_bin0)
    assert [int(float(r["epoch"])) for r in _metrics(run) if r.get("train_acc")] == [0, 1, 2]  # every epoch kept
