"""The CNN column of the graph-recognition study reads a run's evaluation, wherever ``scripts/evaluate.py`` wrote it."""

import csv
import shutil

import pytest

from prlearn.errors import PrlearnError
from prlearn.shape.recognition import cnn_accuracy


def test_cnn_column_reads_a_runs_eval_or_an_evaluation_folder(smoke_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(smoke_run[1], run, ignore=shutil.ignore_patterns("onnx", "bin*"))
    rows = [r for r in csv.DictReader(open(run / "eval" / "accuracy_vs_extent.csv")) if r["sensor"] == "crisp"]
    row = rows[len(rows) // 2]
    inside = float(row["extent_hi_px"])  # the crisp row whose bin ends at the silhouette's extent
    assert cnn_accuracy(run, inside) == pytest.approx(float(row["accuracy"]))
    shutil.copytree(run / "eval", run / "eval_6s")  # out= of scripts/evaluate.py
    assert cnn_accuracy(run / "eval_6s", inside) == pytest.approx(float(row["accuracy"]))
    assert cnn_accuracy(run, 1000.0) != cnn_accuracy(run, 1000.0)  # no such extent: NaN, as the study's other columns
    with pytest.raises(PrlearnError, match=r"^graph_recognition.cnn_run: .*nosuch: no report.json"):
        cnn_accuracy(tmp_path / "nosuch", 12.0)
