"""The CNN column of the recognition study reads a run's evaluation, wherever ``scripts/evaluate.py`` wrote it."""

import pytest

from prlearn.errors import PrlearnError
from prlearn.files import write_csv
from prlearn.shape.recognition import cnn_accuracy

COLUMNS = ["sensor", "extent_lo_px", "extent_hi_px", "accuracy", "count"]


def test_cnn_column_reads_a_runs_eval_or_an_evaluation_folder(tmp_path):
    run = tmp_path / "run"
    write_csv(run / "eval" / "accuracy_vs_extent.csv", [
        {"sensor": "crisp", "extent_lo_px": 10, "extent_hi_px": 12, "accuracy": 0.5, "count": 4},
        {"sensor": "blurry", "extent_lo_px": 10, "extent_hi_px": 12, "accuracy": 0.25, "count": 4}], COLUMNS)
    write_csv(run / "eval_6s" / "accuracy_vs_extent.csv", [
        {"sensor": "crisp", "extent_lo_px": 10, "extent_hi_px": 12, "accuracy": 0.75, "count": 4}], COLUMNS)
    assert cnn_accuracy(run, 12.0) == 0.5  # the crisp row whose bin ends at the silhouette's extent
    assert cnn_accuracy(run / "eval_6s", 11.0) == 0.75  # out= of scripts/evaluate.py
    assert cnn_accuracy(run, 20.0) != cnn_accuracy(run, 20.0)  # no such extent: NaN, as the study's other columns
    with pytest.raises(PrlearnError, match=r"^recognition.cnn_run: no accuracy_vs_extent.csv in .*nosuch"):
        cnn_accuracy(tmp_path / "nosuch", 12.0)
