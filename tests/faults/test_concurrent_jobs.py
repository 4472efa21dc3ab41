"""Two jobs never step on each other: a second render of the same dataset and shard is refused in one line while the
first runs (the first's in-flight files untouched), and a killed job's lock does not block the next."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from prlearn.errors import PrlearnError
from prlearn.files import job_lock
from prlearn.render import render_dataset


def _lock_path(spec, owner="shard0of1"):
    return spec.path.parent / f".{spec.name}.{owner}.lock"


def test_a_second_render_of_a_dataset_being_written_is_refused_and_touches_nothing(tiny_spec):
    spec = tiny_spec()
    render_dataset(spec, progress=False)
    in_flight = spec.path / "crisp" / ".in_flight.shard0of1.x.tmp"  # what the first job's writer has open
    in_flight.write_bytes(b"half a PNG")
    with job_lock(_lock_path(spec), "the first job"):
        with pytest.raises(PrlearnError, match=r"^dataset.name: .*tiny \(shard0of1\): another job is at work on it"):
            render_dataset(spec, progress=False)
        with pytest.raises(PrlearnError, match=r"another job is at work on it"):
            render_dataset(spec, progress=False, overwrite=True)
    assert in_flight.read_bytes() == b"half a PNG" and (spec.path / "manifest.csv").is_file()
    assert render_dataset(spec, progress=False).complete  # the lock is gone with the first job


def test_another_shard_of_the_same_dataset_is_not_blocked(tiny_spec):
    spec = tiny_spec()
    with job_lock(_lock_path(spec, "shard0of2"), "shard 0"):
        report = render_dataset(spec, shard=1, num_shards=2, progress=False)
    assert report.rendered > 0 and not report.complete  # shard 0's chunks are still to do


def test_a_killed_jobs_lock_does_not_block_the_next(tiny_spec, tmp_path):
    spec = tiny_spec()
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from prlearn.files import job_lock\n"
        f"with job_lock({str(_lock_path(spec))!r}, 'holder'):\n"
        "    print('held', flush=True); time.sleep(600)")], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    with pytest.raises(PrlearnError, match=r"another job is at work on it"):
        render_dataset(spec, progress=False)
    holder.send_signal(signal.SIGKILL)
    holder.wait(timeout=30)
    time.sleep(0.1)
    assert render_dataset(spec, progress=False).complete


def test_a_second_training_of_the_same_bin_into_one_run_folder_is_refused(smoke_renders, tmp_path):
    from prlearn.tasks.learning import bin_lock, run_train
    from tests.faults.conftest import smoke_config

    run = tmp_path / "run"
    with bin_lock(run, 0):  # the first job, training bin 0 there now
        with pytest.raises(PrlearnError, match=r"^hydra.run.dir: bin 0 of .*run: another job is at work on it"):
            run_train(smoke_config(smoke_renders), run)
    assert not (run / "bin0" / "checkpoints").exists()  # nothing of the second job's beside the first's
