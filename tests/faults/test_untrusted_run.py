"""A run folder is data, not code: a crafted pickle in any checkpoint a job reads is refused before it runs."""

from __future__ import annotations

import os
import shutil

import pytest
import torch
import yaml

from prlearn.config.learning import train_settings
from prlearn.errors import PrlearnError
from prlearn.learn.checkpoints import load_bin_network, load_recognizer
from prlearn.learn.model import ModelConfig
from prlearn.learn.run import checkpoint_path, done_path
from prlearn.learn.training import train_bin
from tests.faults.conftest import smoke_config


class Payload:
    """Unpickling this runs a shell command that creates ``marker``: what a crafted checkpoint would do."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


def _plant(path, marker):
    """A checkpoint with every key a resume, a warm start or a loader looks for, and the payload inside it."""
    real = torch.load(path, map_location="cpu", weights_only=True)
    torch.save({**real, "loops": Payload(marker), "state_dict": {**real["state_dict"], "evil": Payload(marker)}}, path)


@pytest.fixture
def run_copy(trained_bin0, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(trained_bin0, copy)
    return copy


def test_the_payload_runs_when_unpickled_without_the_allow_list(run_copy, tmp_path):
    """The planted file is a real threat: a plain pickle load runs it (so the tests below can fail)."""
    marker = tmp_path / "ran"
    _plant(checkpoint_path(run_copy, 0), marker)
    torch.load(checkpoint_path(run_copy, 0), map_location="cpu", weights_only=False)
    assert marker.exists()


def test_resuming_from_a_crafted_last_checkpoint_runs_nothing(run_copy, tmp_path):
    marker = tmp_path / "ran"
    _plant(checkpoint_path(run_copy, 0, "last"), marker)
    done_path(run_copy, 0).unlink()  # unfinished: training resumes from last.ckpt
    settings = train_settings(smoke_config(_renders_of(run_copy)))
    with pytest.raises(PrlearnError, match=r"not a checkpoint this bin can resume from"):
        train_bin(settings, run_copy, 0, settings.dataset.path, settings.outliers.path)
    assert not marker.exists()


def test_a_warm_start_from_a_crafted_best_checkpoint_runs_nothing(run_copy, tmp_path):
    marker = tmp_path / "ran"
    _plant(checkpoint_path(run_copy, 0), marker)
    settings = train_settings(smoke_config(_renders_of(run_copy), "bin=1"))
    assert settings.warm_start  # bin 1 starts from bin 0's best.ckpt
    with pytest.raises(PrlearnError, match=r"best.ckpt: not a checkpoint of a prlearn bin network"):
        train_bin(settings, run_copy, 1, settings.dataset.path, settings.outliers.path)
    assert not marker.exists()


def test_loading_a_crafted_best_checkpoint_for_inference_runs_nothing(run_copy, tmp_path):
    marker = tmp_path / "ran"
    _plant(checkpoint_path(run_copy, 0), marker)
    expected = ModelConfig.from_dict(yaml.safe_load((run_copy / "config.yaml").read_text())["model"])
    with pytest.raises(PrlearnError, match=r"best.ckpt: not a checkpoint of a prlearn bin network"):
        load_bin_network(checkpoint_path(run_copy, 0), expected, 0)
    with pytest.raises(PrlearnError):
        load_recognizer(run_copy)
    assert not marker.exists()


def _renders_of(run):
    return yaml.safe_load((run / "config.yaml").read_text())["paths"]["renders"]
