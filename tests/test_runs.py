"""prlearn.runs: a run folder and its evaluation as typed values; a damaged file is a one-line error naming it."""

import json
import shutil

import pytest

from prlearn.errors import PrlearnError
from prlearn.runs import Evaluation, Run


@pytest.fixture
def run(smoke_run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(smoke_run[1], copy, ignore=shutil.ignore_patterns("onnx"))
    return copy


def test_a_run_and_its_evaluation_read_as_the_report_says(run):
    report = json.loads((run / "eval" / "report.json").read_text())
    opened = Run.open(run)
    assert len(opened.bins) == 5 and opened.finished_bins == (0, 1, 2, 3, 4) and opened.routing == "blend"
    assert opened.checkpoint(2).is_file() and opened.temperature(2) == pytest.approx(report["temperatures"][2])
    ev = opened.evaluation()
    assert ev.accuracy == report["accuracy"] and ev.large_px == 16.0
    assert [(r.bin, r.sensor, r.accuracy_large) for r in ev.by_bin] == [
        (r["bin"], r["sensor"], r["accuracy_extent_ge_16px"]) for r in report["accuracy_by_bin"]]
    assert ev.novelty.energy_thresholds_by_bin == tuple(report["novelty"]["energy_threshold_at_95_recall_by_bin"])
    assert ev.novelty.scores["energy"].auroc == report["novelty"]["energy"]["auroc"]
    assert ev.tracks.decision.threshold == report["tracks"]["decision"]["threshold"]
    assert ev.fusion().gate.frames == report["tracks"]["frames_reported"]
    assert {r.bin for r in ev.sensor_sweep} == {None, 0, 1, 2, 3, 4}
    assert Evaluation.find(run) == ev  # a run folder stands for its own evaluation


@pytest.mark.parametrize("content", ["- a\n- list\n", "bins: [unclosed\n", ""])
def test_a_damaged_run_config_is_a_one_line_error_naming_it(run, content):
    (run / "config.yaml").write_text(content)
    with pytest.raises(PrlearnError, match=rf"^{run / 'config.yaml'}: (unreadable|not a run config)"):
        Run.open(run)


@pytest.mark.parametrize("damage", ["[]", "{", '{"accuracy": 0.5}', "accuracy_by_bin"])
def test_a_damaged_report_is_a_one_line_error_naming_it(run, damage):
    path = run / "eval" / "report.json"
    if damage == "accuracy_by_bin":
        report = json.loads(path.read_text())
        report["accuracy_by_bin"][0].pop("count")
        damage = json.dumps(report)
    path.write_text(damage)
    with pytest.raises(PrlearnError, match=rf"^{path}"):
        Run.open(run).evaluation()


@pytest.mark.parametrize("content", ["- a\n- list\n", "bins: [unclosed\n", ""])
def test_evaluate_and_export_refuse_a_damaged_run_config_in_one_line(run, content):
    from prlearn.tasks.evaluation import run_evaluate, run_export

    (run / "config.yaml").write_text(content)
    for task in (run_evaluate, run_export):
        with pytest.raises(PrlearnError, match=rf"^{run / 'config.yaml'}: (unreadable|not a run config)"):
            task(run)
