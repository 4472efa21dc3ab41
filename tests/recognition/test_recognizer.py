"""prlearn.Recognizer on a trained smoke run: the evaluation's answers image for image through both backends, the
reasons when there is no answer, the novelty gate at the evaluation's rate, tracks as the evaluation fuses them."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from prlearn import Recognizer
from prlearn.errors import PrlearnError
from prlearn.files import read_png
from prlearn.learn.data import load_bin
from prlearn.learn.fusion import FittedFusion
from prlearn.learn.track_evaluation import load_track_frames, load_track_logits
from prlearn.runs import Run


@pytest.fixture(scope="module")
def run(smoke_run, tmp_path_factory):
    """A copy of the smoke run (other modules evaluate the shared one again with other settings)."""
    copy = tmp_path_factory.mktemp("recognizer") / "run"
    shutil.copytree(smoke_run[1], copy)
    return copy


@pytest.fixture(scope="module")
def recognizers(run):
    return {"torch": Recognizer.load(run), "onnx": Recognizer.load(run / "onnx" / "recognizer.onnx")}


@pytest.fixture(scope="module")
def predictions(run):
    rows = list(csv.DictReader(open(run / "eval" / "predictions.csv")))
    return rows, np.stack([read_png(r["image"]) for r in rows]), np.array([float(r["phase_deg"]) for r in rows])


@pytest.mark.parametrize("backend", ["torch", "onnx"])
def test_recognize_gives_the_evaluations_predictions_image_for_image(recognizers, predictions, backend):
    rows, images, phase = predictions
    answers = recognizers[backend].recognize(images, phase)
    assert len(answers) == len(rows) > 100
    assert [a.best for a in answers] == [r["predicted"] for r in rows]
    np.testing.assert_allclose([a.probability for a in answers], [float(r["probability"]) for r in rows], atol=1e-5)
    for a in answers:  # an answered image has calibrated probabilities over the run's classes
        assert a.probabilities.shape == (6,) and a.probabilities.sum() == pytest.approx(1.0)
        assert (a.name is None) == (a.reason is not None) and a.bin is not None


def test_both_backends_agree_on_every_name(recognizers, predictions):
    _, images, phase = predictions
    torch_names = [a.name for a in recognizers["torch"].recognize(images, phase)]
    onnx_names = [a.name for a in recognizers["onnx"].recognize(images, phase)]
    assert torch_names == onnx_names


def test_one_image_gives_one_answer_and_uint16_equals_float(recognizers, predictions):
    _, images, phase = predictions
    recognizer = recognizers["torch"]
    one = recognizer.recognize(images[3], float(phase[3]))
    assert one.name == recognizer.recognize(images[3:4], phase[3:4])[0].name
    as_float = recognizer.recognize(images[3].astype(np.float32) / 65535, float(phase[3]))
    assert as_float.probability == pytest.approx(one.probability, abs=1e-6)
    bigger = np.zeros((96, 96), np.uint16) + images[3].min()  # the same object pasted into a larger frame
    bigger[32:64, 32:64] = images[3]
    assert recognizer.recognize(bigger, float(phase[3])).best == one.best


@pytest.mark.parametrize("backend", ["torch", "onnx"])
def test_images_without_an_answer_get_none_and_the_reason(recognizers, predictions, backend):
    _, images, phase = predictions
    good = images[0].astype(np.float32) / 65535
    nan = good.copy()
    nan[3, 4] = np.nan
    bad = {"blank": np.zeros_like(good), "saturated": np.ones_like(good), "nan": nan, "inf": np.where(good > 0, good, np.inf),
           "out of range": good * 3.0, "phase": good}
    phases = {k: (175.0 if k == "phase" else float(phase[0])) for k in bad}
    answers = recognizers[backend].recognize(np.stack(list(bad.values())), np.array(list(phases.values())))
    reasons = dict(zip(bad, (a.reason for a in answers)))
    assert reasons == {"blank": "blank", "saturated": "blank", "nan": "non-finite", "inf": "non-finite",
                       "out of range": "out of range", "phase": "phase outside every bin"}
    assert all(a.name is None and a.best is None and not a.novel for a in answers)


def test_the_novelty_gate_flags_the_held_out_objects_at_the_evaluations_rate(run, recognizers):
    run_ = Run.open(run)
    evaluation = run_.evaluation()
    novel = load_bin(Path(run_.config["paths"]["renders"]) / "smoke_novel", None, "test",
                     tuple(run_.config["data"]["sensors"]), classes=recognizers["onnx"].class_names)
    assert len(novel) == evaluation.novelty.novel_images > 50
    flagged = np.mean([a.novel for a in recognizers["onnx"].recognize(novel.unit_images(np.arange(len(novel))),
                                                                       novel.phase_deg)])
    assert flagged > 0.0 and flagged == pytest.approx(evaluation.novelty.novel_flagged, abs=1e-9)
    known = [a.novel for a in recognizers["torch"].recognize(*_test_images(run_))]
    assert np.mean(known) == pytest.approx(evaluation.novelty.known_flagged, abs=1e-9)


def _test_images(run_: Run) -> tuple[np.ndarray, np.ndarray]:
    test = load_bin(Path(run_.config["paths"]["renders"]) / "smoke", None, "test", tuple(run_.config["data"]["sensors"]))
    return test.unit_images(np.arange(len(test))), test.phase_deg


@pytest.mark.parametrize("backend", ["torch", "onnx"])
@pytest.mark.parametrize("which", ["test", "novel"])
def test_a_track_reproduces_the_evaluations_fused_decisions_frame_for_frame(run, recognizers, backend, which):
    """Every known test track and every novel track, frame by frame through the recogniser: the posterior after each
    frame, the frame of the decision and the track gate's verdict equal what the evaluation computed from its logits."""
    cfg = Run.open(run).config
    dataset = Path(cfg["paths"]["renders"]) / ("smoke_tracks" if which == "test" else "smoke_novel_tracks")
    recognizer = recognizers[backend]
    frames = load_track_frames(dataset, "test", tuple(cfg["data"]["sensors"]), recognizer.class_names)
    data = frames.images
    order = np.lexsort((frames.frame, frames.track, data.bins, data.objects, data.sensors))  # as track_logits groups
    length = int(frames.frame.max()) + 1
    stored = load_track_logits(run / "eval" / "track_logits.npz")[which]
    fit = FittedFusion.read(run / "eval" / "track_fusion.json")
    posterior = fit.fusion.posterior(stored.logits)
    reached = posterior.max(axis=-1) >= fit.threshold
    novel = fit.gate.flags(fit.fusion, stored.logits, stored.bins)
    assert len(stored) == len(order) // length > 0
    for k, head in enumerate(range(0, len(order), length)):
        track = recognizer.track()
        for t, i in enumerate(order[head:head + length]):
            track.update(data.image(i), float(data.phase_deg[i]))
            np.testing.assert_allclose(track.posterior, posterior[k, t], atol=1e-5)
            assert track.decided == bool(reached[k, :t + 1].any())
        assert track.decided_at == (int(reached[k].argmax()) + 1 if reached[k].any() else None)
        assert track.novel == bool(novel[k])
        expected = recognizer.class_names[posterior[k, track.decided_at - 1].argmax()] if track.decided else None
        assert track.name == (None if track.novel else expected)


@pytest.mark.parametrize("images, phase, message", [
    (np.zeros((2, 3, 32, 32), np.uint16), [10.0, 10.0], r"^images: shape \(2, 3, 32, 32\)"),
    (np.zeros((32, 32), np.uint8), 10.0, r"^images: dtype uint8 is not the stored convention"),
    (np.zeros((3, 32, 32), np.uint16), [10.0, 20.0], r"^phase_deg: 2 angle\(s\) for 3 image\(s\)"),
    (np.zeros((3, 32, 32), np.uint16), 10.0, r"^phase_deg: 1 angle\(s\) for 3 image\(s\)"),
])
def test_bad_input_is_a_one_line_error_naming_it(recognizers, images, phase, message):
    for recognizer in recognizers.values():
        with pytest.raises(PrlearnError, match=message):
            recognizer.recognize(images, phase)


def test_the_exported_graph_says_which_frame_size_it_takes(recognizers):
    with pytest.raises(PrlearnError, match=r"^images: 64 x 64 px, but this model takes 32 x 32"):
        recognizers["onnx"].recognize(np.zeros((64, 64), np.uint16), 10.0)


def test_a_sidecar_of_other_classes_is_refused(run, tmp_path):
    folder = tmp_path / "onnx"
    shutil.copytree(run / "onnx", folder)
    gates = json.loads((folder / "recognizer.json").read_text())
    (folder / "recognizer.json").write_text(json.dumps({**gates, "class_names": gates["class_names"][::-1]}))
    with pytest.raises(PrlearnError, match=r"recognizer.json: written for the classes \['eros'"):
        Recognizer.load(folder / "recognizer.onnx")


def test_a_run_without_an_evaluation_answers_with_the_gate_off_and_refuses_tracks(run, tmp_path, caplog):
    bare = tmp_path / "run"
    shutil.copytree(run, bare, ignore=shutil.ignore_patterns("eval"))
    recognizer = Recognizer.load(bare)
    assert "novelty gate is off" in caplog.text
    with pytest.raises(PrlearnError, match=r"has no fitted track fusion; evaluate the run"):
        recognizer.track()


def test_the_door_loads_no_training_rendering_or_plotting_and_onnx_loads_no_torch(run):
    probe = f"""
import sys, numpy as np
from prlearn import Recognizer
r = Recognizer.load({str(run / "onnx" / "recognizer.onnx")!r})
r.recognize(np.zeros((32, 32), np.uint16), 10.0)
print(sorted(m for m in ("torch", "mitsuba", "drjit", "lightning", "hydra", "matplotlib") if m in sys.modules))
r = Recognizer.load({str(run)!r})
r.recognize(np.zeros((32, 32), np.uint16), 10.0)
print(sorted(m for m in ("torch", "mitsuba", "drjit", "lightning", "hydra", "matplotlib") if m in sys.modules))
"""
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split("\n")[:2] == ["[]", "['torch']"]


def test_an_empty_batch_gives_no_answers(recognizers):
    assert recognizers["torch"].recognize(np.zeros((0, 32, 32), np.uint16), np.zeros(0)) == []


def test_big_endian_uint16_as_fits_stores_it_is_the_stored_convention(recognizers, predictions):
    _, images, phase = predictions
    native = recognizers["torch"].recognize(images[:4], phase[:4])
    swapped = recognizers["torch"].recognize(images[:4].astype(">u2"), phase[:4])
    assert [a.probability for a in swapped] == [a.probability for a in native]


@pytest.mark.parametrize("phase, message", [(None, r"^phase_deg: missing"), ("high", r"^phase_deg: must be numbers")])
def test_a_missing_or_wordy_phase_is_a_one_line_error(recognizers, phase, message):
    with pytest.raises(PrlearnError, match=message):
        recognizers["torch"].recognize(np.zeros((32, 32), np.uint16), phase)


def test_an_export_folder_loads_and_without_its_gates_the_gate_is_off_with_a_warning(run, tmp_path, caplog):
    folder = tmp_path / "onnx"
    shutil.copytree(run / "onnx", folder)
    assert Recognizer.load(folder).thresholds is not None  # the folder stands for its recognizer.onnx
    (folder / "recognizer.json").unlink()
    recognizer = Recognizer.load(folder / "recognizer.onnx")
    assert recognizer.thresholds is None and "novelty gate is off" in caplog.text


def test_an_evaluation_of_other_classes_or_none_is_refused(run, tmp_path):
    other = tmp_path / "eval"
    shutil.copytree(run / "eval", other)
    report = json.loads((other / "report.json").read_text())
    (other / "report.json").write_text(json.dumps({**report, "class_names": report["class_names"][::-1]}))
    with pytest.raises(PrlearnError, match=r"^evaluation: .* evaluated networks of the classes \['eros'"):
        Recognizer.load(run / "onnx" / "recognizer.onnx", evaluation=other)
    with pytest.raises(PrlearnError, match=r"^evaluation: .*nosuch holds no report.json"):
        Recognizer.load(run, evaluation=tmp_path / "nosuch")
