"""The machine says no: an output folder that cannot be written is named in one line before any work, and a
file-size limit (or a full disk) during export is one line that leaves no half-written graph behind."""

from __future__ import annotations

import shutil
import subprocess
import sys
import time

import pytest

from prlearn.errors import PrlearnError
from prlearn.tasks.evaluation import run_evaluate, run_export


@pytest.fixture
def run(smoke_run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(smoke_run[1], copy, ignore=shutil.ignore_patterns("onnx"))
    return copy


@pytest.mark.parametrize("task", [run_evaluate, run_export])
def test_an_out_folder_that_cannot_be_made_is_named_before_any_work(run, tmp_path, task):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    start = time.perf_counter()
    with pytest.raises(PrlearnError, match=rf"^out: {blocker / 'x'} is not a folder this job can write into"):
        task(run, out=str(blocker / "x"))
    assert time.perf_counter() - start < 5  # refused before the sets are rendered or a network is loaded


def test_a_file_size_limit_during_export_is_one_line_and_leaves_no_temporary(run):
    probe = f"""
import resource, sys
from prlearn.errors import PrlearnError
from prlearn.tasks.evaluation import run_export
resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))  # smaller than one bin's graph
try:
    run_export({str(run)!r})
except PrlearnError as exc:
    print("error:", exc)
"""
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.startswith(f"error: {run / 'onnx' / 'bin0.onnx'}: cannot write the exported graph")
    assert not list((run / "onnx").glob("*.tmp*")), sorted(p.name for p in (run / "onnx").iterdir())
