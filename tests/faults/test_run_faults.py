"""Faults against a training run folder and what is read back from it: another config on resume, damaged
checkpoints, calibration and bookkeeping files, checkpoints in the wrong slot, damaged ONNX files."""

from __future__ import annotations

import os
import shutil

import pytest
import yaml

from prlearn.config.learning import schema_defaults, train_settings
from prlearn.errors import PrlearnError
from prlearn.learn.calibration import bin_temperature
from prlearn.learn.checkpoints import load_bin_network
from prlearn.learn.evaluation import onnx_predictor, onnx_routing
from prlearn.learn.model import ModelConfig
from prlearn.learn.run import bin_dir, calibration_path, checkpoint_path, done_path, start_run
from prlearn.learn.training import train_bin
from prlearn.tasks.learning import run_train
from tests.faults.conftest import smoke_config

DAMAGE = {"empty": b"", "random bytes": os.urandom(4096), "text": b"not a checkpoint\n", "zeros": bytes(1024)}


@pytest.fixture
def run_copy(trained_bin0, tmp_path):
    """A writable copy of the trained smoke run."""
    copy = tmp_path / "run"
    shutil.copytree(trained_bin0, copy)
    return copy


def _truncated(path) -> bytes:
    data = path.read_bytes()
    return data[: len(data) // 2]


@pytest.mark.parametrize("override", ["optim.outlier_weight=0.0", "model.fc=[16,16,16]", "trainer.max_epochs=5",
                                      "seed=1", "data.batch_size=16", "warm_start=false", "dataset.seed=7",
                                      "data.source=stream", "callbacks=early_stopping"])
def test_resuming_a_run_with_another_training_config_is_refused(smoke_renders, run_copy, override):
    before = (run_copy / "config.yaml").read_bytes()
    with pytest.raises(PrlearnError, match=r"^run_dir: .* was trained with another config \(differs in: "):
        run_train(smoke_config(smoke_renders, override), run_copy)
    assert (run_copy / "config.yaml").read_bytes() == before  # the run still describes what trained it


@pytest.mark.parametrize("override", ["progress=true", "data.num_workers=0", "eval.batch_size=256",
                                      "routing=operational", "render.batch_size=7", "trainer.accelerator=cpu"])
def test_resuming_with_another_where_or_how_setting_is_allowed(smoke_renders, run_copy, override):
    run_train(smoke_config(smoke_renders, override), run_copy)
    key, value = override.split("=")
    saved = yaml.safe_load((run_copy / "config.yaml").read_text())
    for part in key.split(".")[:-1]:
        saved = saved[part]
    assert saved[key.split(".")[-1]] == yaml.safe_load(value)


def test_a_run_that_failed_before_training_takes_the_corrected_config(smoke_renders, tmp_path):
    run = tmp_path / "run"
    start_run(run, {**smoke_config(smoke_renders), "bin": "all"})
    corrected = {**smoke_config(smoke_renders, "seed=5"), "bin": "all"}
    start_run(run, corrected)
    assert yaml.safe_load((run / "config.yaml").read_text())["seed"] == 5


def test_a_run_trained_before_an_option_existed_resumes_while_the_option_is_at_its_default(smoke_renders, run_copy):
    saved = yaml.safe_load((run_copy / "config.yaml").read_text())
    del saved["stream"]["shape_variants"]  # as a run config written before the option existed
    (run_copy / "config.yaml").write_text(yaml.safe_dump(saved, sort_keys=False))
    config = {**smoke_config(smoke_renders), "bin": "all"}
    start_run(run_copy, config, defaults=schema_defaults())  # at the default: trains what the run trained
    with pytest.raises(PrlearnError, match="differs in: stream.shape_variants"):
        start_run(run_copy, {**config, "stream": {**config["stream"], "shape_variants": 4}}, defaults=schema_defaults())


def test_overwrite_starts_over_and_removes_only_the_runs_own_files(smoke_renders, run_copy):
    (run_copy / "notes.txt").write_text("mine")
    (run_copy / "bin_notes.txt").write_text("mine too")  # a user's file whose name starts like the run's folders
    (run_copy / "binaries").mkdir()
    (run_copy / "binaries" / "data.npy").write_bytes(b"x")
    (run_copy / "eval").mkdir()
    config = smoke_config(smoke_renders, "optim.outlier_weight=0.0", "overwrite=true")
    start_run(run_copy, {**config, "bin": "all"}, overwrite=True)
    assert (run_copy / "notes.txt").read_text() == "mine" and (run_copy / "bin_notes.txt").read_text() == "mine too"
    assert sorted(p.name for p in run_copy.iterdir()) == ["bin_notes.txt", "binaries", "config.yaml", "notes.txt"]
    assert (run_copy / "binaries" / "data.npy").read_bytes() == b"x"


@pytest.mark.parametrize("damage", [*DAMAGE, "truncated"])
@pytest.mark.parametrize("which", ["best", "last"])
def test_a_damaged_checkpoint_is_a_one_line_error_naming_it(run_copy, damage, which):
    path = checkpoint_path(run_copy, 0, which)
    path.write_bytes(_truncated(path) if damage == "truncated" else DAMAGE[damage])
    expected = ModelConfig.from_dict(yaml.safe_load((run_copy / "config.yaml").read_text())["model"])
    if which == "best":
        with pytest.raises(PrlearnError, match=rf"^{path}: not a checkpoint of a prlearn bin network"):
            load_bin_network(path, expected, 0)
    else:
        done_path(run_copy, 0).unlink()  # unfinished: the next run resumes from last.ckpt
        settings = train_settings(smoke_config(_renders_of(run_copy)))
        with pytest.raises(PrlearnError, match=rf"^{path}: not a checkpoint this bin can resume from"):
            train_bin(settings, run_copy, 0, settings.dataset.path, settings.outliers.path)


def _renders_of(run) -> str:
    return yaml.safe_load((run / "config.yaml").read_text())["paths"]["renders"]


def test_a_checkpoint_in_another_bins_slot_is_refused(run_copy):
    expected = ModelConfig.from_dict(yaml.safe_load((run_copy / "config.yaml").read_text())["model"])
    (bin_dir(run_copy, 3) / "checkpoints").mkdir(parents=True)
    shutil.copy(checkpoint_path(run_copy, 0), checkpoint_path(run_copy, 3))
    with pytest.raises(PrlearnError, match=r"a network of bin 0 in the slot of bin 3"):
        load_bin_network(checkpoint_path(run_copy, 3), expected, 3)
    assert load_bin_network(checkpoint_path(run_copy, 0), expected, 0)[1]  # its own slot loads


@pytest.mark.parametrize("content", [b"", b"{", b"[1, 2]", b"\xff\xfe", b'{"temperature": -1}',
                                     b'{"temperature": "hot"}', b'{"temperature": 0}', b'{"temperature": 1e-45}'])
def test_a_damaged_calibration_file_is_a_one_line_error_naming_it(run_copy, content):
    path = calibration_path(run_copy, 0)
    path.write_bytes(content)
    with pytest.raises(PrlearnError, match=rf"^{path}: "):
        bin_temperature(run_copy, 0)


@pytest.mark.parametrize("content", [b"", b"{", b"[]", b"\x00\x01"])
def test_a_damaged_done_file_is_a_one_line_error_naming_it(smoke_renders, run_copy, content):
    done_path(run_copy, 0).write_bytes(content)
    with pytest.raises(PrlearnError, match=rf"^{done_path(run_copy, 0)}: "):
        run_train(smoke_config(smoke_renders), run_copy)


@pytest.mark.parametrize("damage", [*DAMAGE, "truncated"])
def test_a_damaged_onnx_file_is_a_one_line_error_naming_it(tmp_path, damage):
    from tests.faults.test_garbage_in import export_tiny

    good = export_tiny(tmp_path / "onnx") / "recognizer.onnx"
    path = tmp_path / "damaged.onnx"
    path.write_bytes(_truncated(good) if damage == "truncated" else DAMAGE[damage])
    for read in (onnx_routing, onnx_predictor):
        with pytest.raises(PrlearnError, match=rf"^{path}: not a (readable|loadable) ONNX"):
            read(path)


def test_a_single_bin_onnx_is_not_taken_for_the_recognizer(tmp_path):
    from tests.faults.test_garbage_in import export_tiny

    with pytest.raises(PrlearnError, match="expected image and phase_deg"):
        onnx_predictor(export_tiny(tmp_path / "onnx") / "bin0.onnx")
