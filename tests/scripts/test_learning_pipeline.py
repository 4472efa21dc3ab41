"""The main job end to end on experiment=smoke: train, resume, evaluate (torch and ONNX), export, parity."""

import json
import logging
import re
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest

from prlearn.errors import PrlearnError
from prlearn.learn.reporting import summary_lines
from prlearn.tasks.evaluation import run_evaluate
from prlearn.tasks.learning import run_train
from tests.composed import composed
from tests.conftest import run_script as _script


def test_pipeline_writes_checkpoints_report_and_onnx(smoke_run):
    _, run, stdout = smoke_run
    for k in range(5):
        assert (run / f"bin{k}" / "checkpoints" / "best.ckpt").is_file()
        assert (run / f"bin{k}" / "logs" / "metrics.csv").is_file()
        assert (run / "onnx" / f"bin{k}.onnx").is_file()
    report = json.loads((run / "eval" / "report.json").read_text())
    assert {r["sensor"] for r in report["accuracy_by_bin"]} == {"crisp", "blurry"}
    assert len(report["accuracy_by_bin"]) == 10
    assert 0.0 <= report["novelty"]["energy"]["auroc"] <= 1.0
    assert 0.0 <= report["novelty"]["energy"]["auroc_correct_known"] <= 1.0
    assert 0.0 <= report["novelty"]["energy_per_bin"]["auroc"] <= 1.0
    assert len(report["novelty"]["energy_threshold_at_95_recall_by_bin"]) == len(report["temperatures"])
    assert len(report["temperatures"]) == 5 and all(t > 0 for t in report["temperatures"])
    for k in range(5):  # temperature scaling, fit on each bin's validation split
        calibration = json.loads((run / f"bin{k}" / "calibration.json").read_text())
        assert calibration["temperature"] == pytest.approx(report["temperatures"][k])
        assert calibration["val_nll_calibrated"] <= calibration["val_nll"] + 1e-9
    done = json.loads((run / "bin0" / "done.json").read_text())
    assert done["outlier_images"] == 48 * 2 * 2  # the default recipe's outlier exposure: 48 objects x 2 views x 2 sensors
    assert 100 < done["peak_rss_mib"] < 24 * 1024 and report["resources"]["seconds"] > 0  # time and memory reported
    assert report["resources"]["peak_rss_mib"] >= done["peak_rss_mib"]  # one process: the peak only grows
    assert set(report["novelty"]["energy"]["auroc_by_object"]) == set(report["novelty"]["novel_objects"])
    assert report["accuracy"] > 0.3  # it learns: chance is 1/6 (measured 0.62 on the smoke data)
    for name in ("confusion.png", "accuracy_vs_extent.png", "accuracy_by_lit_radius.png", "novelty.png", "confusion.csv",
                 "accuracy_vs_extent.csv", "accuracy_by_object.csv", "novelty_by_object.csv"):
        assert (run / "eval" / name).stat().st_size > 100
    for k in range(5):  # every large test image of a bin falls in one lit-radius range
        lit = [r for r in report["accuracy_by_lit_radius"] if r["bin"] == k]
        large = sum(r["count_extent_ge_16px"] for r in report["accuracy_by_bin"] if r["bin"] == k)
        assert sum(r["count"] for r in lit) == large and sum(r["share"] for r in lit) == pytest.approx(1.0)
    assert (run / "eval" / "accuracy_by_lit_radius.csv").stat().st_size > 100
    extents = np.loadtxt(run / "eval" / "accuracy_vs_extent.csv", delimiter=",", skiprows=1, usecols=1)
    assert extents.min() <= 2.0  # the sweep reaches down to 2 px
    assert "run folder:" in stdout and "novelty (energy): AUROC" in stdout


def test_pipeline_fuses_rendered_tracks_of_known_and_novel_objects(smoke_run):
    _, run, stdout = smoke_run
    tracks = json.loads((run / "eval" / "report.json").read_text())["tracks"]
    assert set(tracks["accuracy_by_frames"]) == {"all", "0", "1", "2", "3", "4"}
    assert all(len(v) == tracks["frames"] == 4 for v in tracks["accuracy_by_frames"].values())
    assert tracks["known_tracks"] == 6 * 5 * 1 * 2 and tracks["novel_tracks"] == 8 * 5 * 1 * 2  # x 2 sensors
    assert 0.0 <= tracks["novelty_auroc"] <= 1.0 and 0.0 <= tracks["ece"] <= 1.0
    assert 0.0 <= tracks["fusion"]["correlation"] <= 1.0
    assert sum(tracks["decision"]["count_by_frames"]) == round(tracks["decision"]["decided_share"] * 60)
    assert sum(r["tracks"] for r in tracks["accuracy_by_lit_radius"]) == tracks["known_tracks"]
    fusion = json.loads((run / "eval" / "track_fusion.json").read_text())  # what a flight user loads
    assert fusion["model"] == tracks["fusion"]["model"] and len(fusion["novelty_threshold_at_95_recall_by_bin"]) == 5
    for name in ("tracks_accuracy.png", "tracks_posteriors.png", "tracks_accuracy_by_frames.csv"):
        assert (run / "eval" / name).stat().st_size > 100
    assert "tracks: " in stdout and "after 4" in stdout


def test_onnx_matches_torch_and_carries_its_metadata(smoke_run):
    tmp, run, _ = smoke_run
    exported = json.loads((run / "onnx" / "export.json").read_text())
    assert exported["max_abs_logit_difference"] < 1e-4
    model = onnx.load(str(run / "onnx" / "recognizer.onnx"))
    meta = {p.key: p.value for p in model.metadata_props}
    assert json.loads(meta["class_names"]) == ["cassini", "hubble", "dawn", "bennu", "itokawa", "eros"]  # catalog order
    assert len(json.loads(meta["bins"])) == 5
    session = ort.InferenceSession(str(run / "onnx" / "recognizer.onnx"), providers=["CPUExecutionProvider"])
    image = np.random.default_rng(0).random((7, 1, 32, 32), dtype=np.float32) * 0.01
    logits = session.run(["logits"], {"image": image, "phase_deg": np.full(7, 40.0, np.float32)})[0]
    assert logits.shape == (7, 6)  # dynamic batch axis
    outside = session.run(["logits"], {"image": image[:1], "phase_deg": np.array([170.0], np.float32)})[0]
    assert np.isnan(outside).all()
    assert meta["routing"] == "blend"  # the default: in the overlap of two training ranges, both networks
    bins = [ort.InferenceSession(str(run / "onnx" / f"bin{k}.onnx"), providers=["CPUExecutionProvider"])
            for k in (0, 1)]
    alone = [b.run(["logits"], {"image": image})[0] for b in bins]
    blended = session.run(["logits"], {"image": image, "phase_deg": np.full(7, 28.0, np.float32)})[0]
    np.testing.assert_allclose(blended, (alone[0] + alone[1]) / 2, atol=1e-5)
    only_first = session.run(["logits"], {"image": image, "phase_deg": np.full(7, 10.0, np.float32)})[0]
    np.testing.assert_allclose(only_first, alone[0], atol=1e-5)


def test_evaluating_the_onnx_export_gives_the_checkpoint_accuracy(smoke_run):
    tmp, run, _ = smoke_run
    torch_report = json.loads((run / "eval" / "report.json").read_text())
    run_evaluate(run, source="onnx", progress=False)
    onnx_report = json.loads((run / "eval" / "report.json").read_text())
    assert onnx_report["source"] == "onnx" and onnx_report["routing"] == torch_report["routing"] == "blend"
    assert onnx_report["accuracy"] == pytest.approx(torch_report["accuracy"], abs=1e-9)


def test_rerunning_a_finished_run_resumes_instead_of_retraining(smoke_run, caplog):
    tmp, run, _ = smoke_run
    cfg = composed("train", "experiment=smoke", f"paths.renders={tmp}/renders", "progress=false")
    before = {k: (run / f"bin{k}" / "checkpoints" / "best.ckpt").stat().st_mtime_ns for k in range(5)}
    with caplog.at_level(logging.INFO, logger="prlearn"):
        run_train(cfg, run)
    assert sum("already trained" in r.getMessage() for r in caplog.records) == 5
    assert before == {k: (run / f"bin{k}" / "checkpoints" / "best.ckpt").stat().st_mtime_ns for k in range(5)}


@pytest.mark.parametrize("overrides, message", [
    (["run_dir=/nonexistent/run"], "error: run_dir: /nonexistent/run is not a training run"),
])
def test_evaluate_bad_run_dir_is_one_line(tmp_path, overrides, message):
    result = _script("evaluate", tmp_path, *overrides)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1].startswith(message)


@pytest.mark.parametrize("changes, message", [
    ({"tracks": True}, "tracks: must be null or a mapping of the keys to change, got True"),
    ({"sensor_sweep": 3}, "sensor_sweep: must be null or a mapping of the keys to change, got 3"),
])
def test_evaluation_changes_that_are_not_a_mapping_are_one_line(smoke_run, changes, message):
    _, run, _ = smoke_run
    with pytest.raises(PrlearnError, match=f"^{re.escape(message)}$"):
        run_evaluate(run, progress=False, **changes)


def test_transfer_tracks_true_on_the_command_line_is_one_line(smoke_run, tmp_path):
    """Not Hydra's reading of ``tracks=VALUE`` as a choice of the ``tracks`` config group, nor a traceback."""
    import trimesh

    _, run, _ = smoke_run
    trimesh.creation.box([16000.0, 8000.0, 6000.0]).export(tmp_path / "box.stl")
    (tmp_path / "box.yaml").write_text("include_builtin: false\nobjects:\n  - {name: eros, kind: asteroid, mesh: box.stl}\n")
    result = _script("transfer", tmp_path, f"run_dir={run}", "tracks=true", f"catalog.path={tmp_path / 'box.yaml'}")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1].startswith(
        "error: tracks: must be null or a mapping of tracks keys to change")


def test_checkpoint_of_another_model_config_is_refused(smoke_run, tmp_path):
    import shutil

    import yaml

    _, run, _ = smoke_run
    other = tmp_path / "other"
    shutil.copytree(run, other, ignore=shutil.ignore_patterns("eval", "onnx"))
    cfg = yaml.safe_load((other / "config.yaml").read_text())
    cfg["model"]["fc"] = [64, 32, 16]
    (other / "config.yaml").write_text(yaml.safe_dump(cfg))
    result = _script("export_onnx", tmp_path, f"run_dir={other}")
    assert result.returncode == 2
    assert "trained with model config" in result.stderr and "evaluate it with the run it came from" in result.stderr


def test_unfinished_run_says_how_to_resume(smoke_run, tmp_path):
    import shutil

    _, run, _ = smoke_run
    partial = tmp_path / "partial"
    shutil.copytree(run, partial, ignore=shutil.ignore_patterns("eval", "onnx"))
    (partial / "bin3" / "done.json").unlink()
    with pytest.raises(PrlearnError, match=r"no finished training for bin\(s\) \[3\].*hydra.run.dir="):
        run_evaluate(partial, progress=False)


def test_warm_start_needs_the_previous_bin(smoke_run, tmp_path):
    tmp, _, _ = smoke_run
    cfg = composed("train", "experiment=smoke", "bin=2", f"paths.renders={tmp}/renders", "progress=false")
    with pytest.raises(PrlearnError, match="warm_start: bin 2 starts from bin 1, which is not trained"):
        run_train(cfg, tmp_path / "fresh")


def test_warm_started_bin_begins_from_the_previous_bins_weights(smoke_run):
    import torch

    _, run, _ = smoke_run
    # bin 1 was initialised from bin 0's best weights: after a few short epochs they are still close.
    w0 = torch.load(run / "bin0" / "checkpoints" / "best.ckpt", weights_only=False)["state_dict"]
    w1 = torch.load(run / "bin1" / "checkpoints" / "best.ckpt", weights_only=False)["state_dict"]
    key = "net.features.0.weight"
    fresh = torch.nn.Conv2d(1, w0[key].shape[0], w0[key].shape[-1]).weight.detach()
    assert (w1[key] - w0[key]).norm() < 0.5 * (fresh - w0[key]).norm()


def test_a_run_fine_tuned_from_another_starts_from_its_weights_on_a_user_catalog(smoke_run, tmp_path):
    """``init_from=RUN``: bin k starts from RUN's bin k network and trains ``warm_epochs``, here on a catalog where a
    user's own mesh replaces one of the run's objects; a run without the bins, or of other objects, is refused."""
    import torch
    import trimesh

    from prlearn.learn.module import RecognizerModule
    from prlearn.learn.training import init_from_run

    tmp, run, _ = smoke_run
    trimesh.creation.box([500.0, 120.0, 80.0]).export(tmp_path / "bar.stl")
    (tmp_path / "mine.yaml").write_text("objects:\n  - {name: bennu, kind: asteroid, mesh: bar.stl}\n")
    args = ("train", "experiment=smoke", "bin=0", f"paths.renders={tmp_path}/renders", "dataset.name=smoke_mine",
            f"catalog.path={tmp_path / 'mine.yaml'}", "warm_epochs=1", "progress=false")
    with pytest.raises(PrlearnError, match=r"^init_from: .*nosuch has no trained network of bin\(s\) \[0\]"):
        run_train(composed(*args, f"init_from={tmp_path / 'nosuch'}"), tmp_path / "refused")
    assert not (tmp_path / "renders").exists()  # refused before anything was rendered
    tuned = run_train(composed(*args, f"init_from={run}"), tmp_path / "tuned")
    assert json.loads((tuned / "bin0" / "done.json").read_text())["epochs"] == 1
    w0 = torch.load(run / "bin0" / "checkpoints" / "best.ckpt", weights_only=False)["state_dict"]
    w1 = torch.load(tuned / "bin0" / "checkpoints" / "best.ckpt", weights_only=False)["state_dict"]
    key = "net.features.0.weight"
    fresh = torch.nn.Conv2d(1, w0[key].shape[0], w0[key].shape[-1]).weight.detach()
    assert (w1[key] - w0[key]).norm() < 0.5 * (fresh - w0[key]).norm()
    cfg = composed(*args)
    other = RecognizerModule(cfg["model"], cfg["optim"], ["a", "b", "c", "d", "e", "f"], 0)
    with pytest.raises(PrlearnError, match=r"^init_from: .* was trained on the objects \['cassini'"):
        init_from_run(other, run, 0, ("a", "b", "c", "d", "e", "f"))


def test_evaluation_takes_other_track_and_sweep_settings_beside_the_runs(smoke_run):
    """Other track and sensor-sweep settings render sets of their own, and with ``out`` the report goes beside the
    run's own."""
    tmp, run, _ = smoke_run
    own = {f.name: f.read_bytes() for f in (run / "eval").iterdir()}
    own_sweep = (tmp / "renders" / "smoke_sensors" / "config.yaml").read_text()
    with pytest.raises(PrlearnError, match=r"^out: must be a folder or null, got 3$"):
        run_evaluate(run, progress=False, renders=tmp / "renders", out=3)
    with pytest.raises(PrlearnError, match=r"^eval.sensor_sweep.name: 'a/b' is not a usable set name"):
        run_evaluate(run, progress=False, renders=tmp / "renders", out=tmp / "eval_long", sensor_sweep={"name": "a/b"})
    report = run_evaluate(run, progress=False, renders=tmp / "renders", out=tmp / "eval_long",
                          tracks={"name": "long", "frames": 6, "frames_reported": 6, "novel_seed": 7007},
                          sensor_sweep={"name": "sensors_b", "seed": 4104, "images_per_object_per_bin": 3})
    assert report["tracks"]["frames"] == 6 and len(report["tracks"]["accuracy_by_frames"]["all"]) == 6
    assert (tmp / "renders" / "smoke_long").is_dir() and (tmp / "renders" / "smoke_novel_long").is_dir()
    assert (tmp / "renders" / "smoke_tracks").is_dir()  # the run's own track sets are kept as they were
    assert "seed: 4104" in (tmp / "renders" / "smoke_sensors_b" / "config.yaml").read_text()
    assert (tmp / "renders" / "smoke_sensors" / "config.yaml").read_text() == own_sweep
    nominal = [r for r in report["sensor_sweep"] if r["sensor"] == "psf_sigma_px_0p5" and r["bin"] == "all"]
    assert nominal[0]["count"] == 6 * 5 * 3  # 6 objects x 5 bins x 3 images
    assert summary_lines(report)[-1] == f"report: {tmp / 'eval_long'}/report.json"
    written = json.loads((tmp / "eval_long" / "report.json").read_text())
    assert written["tracks"]["frames"] == 6 and (tmp / "eval_long" / "track_fusion.json").is_file()
    assert {f.name: f.read_bytes() for f in (run / "eval").iterdir()} == own  # RUN/eval as it was


def _member_copy(run: Path, where: Path, temperature_factor: float = 2.0) -> Path:
    """A copy of a run's networks as another run, each bin's temperature multiplied by ``temperature_factor``."""
    import shutil

    member = where / "member"
    shutil.copytree(run, member, ignore=shutil.ignore_patterns("eval", "onnx"))
    for path in member.glob("bin*/calibration.json"):
        calibration = json.loads(path.read_text())
        path.write_text(json.dumps({**calibration, "temperature": temperature_factor * calibration["temperature"]}))
    return member


def test_an_ensemble_of_runs_is_evaluated_and_exported_beside_the_run(smoke_run, tmp_path):
    """``members=[RUN2]``: each bin's logits the mean of the runs' calibrated logits, read from their folders; the
    report and the ONNX files go to ``out``, the run's own left as they were."""
    import torch

    from prlearn.learn import load_recognizer
    from prlearn.learn.export import parity_images
    from prlearn.tasks.evaluation import run_export

    tmp, run, _ = smoke_run
    member = _member_copy(run, tmp_path)  # the same weights at twice the temperature: logits 0.75 of the run's
    images, phase = parity_images(tmp / "renders" / "smoke", "crisp", 16)
    with torch.no_grad():
        own = load_recognizer(run)(torch.from_numpy(images), torch.from_numpy(phase))
        ensemble = load_recognizer(run, members=(member,))(torch.from_numpy(images), torch.from_numpy(phase))
    torch.testing.assert_close(ensemble, 0.75 * own)
    own_eval = {f.name: f.read_bytes() for f in (run / "eval").iterdir()}
    report = run_evaluate(run, progress=False, renders=tmp / "renders", out=tmp_path / "eval_ensemble",
                          members=[str(member)])
    assert report["members"] == [str(member)] and report["accuracy"] == pytest.approx(
        json.loads((run / "eval" / "report.json").read_text())["accuracy"])  # the same argmax
    assert (tmp_path / "eval_ensemble" / "track_fusion.json").is_file()
    own_temperatures = json.loads((run / "eval" / "report.json").read_text())["temperatures"]
    assert report["member_temperatures"] == [[pytest.approx(t), pytest.approx(2 * t)] for t in own_temperatures]
    assert summary_lines(report)[1] == f"ensemble: {run} with {member} (mean of calibrated logits)"
    assert {f.name: f.read_bytes() for f in (run / "eval").iterdir()} == own_eval
    _transfer_of_the_ensemble(tmp, run, member, tmp_path / "eval_ensemble", tmp_path)
    exported = run_export(run, renders=tmp / "renders", members=[str(member)], out=tmp_path / "onnx_ensemble")
    assert exported["max_abs_logit_difference"] < 1e-4
    meta = {p.key: p.value for p in onnx.load(str(tmp_path / "onnx_ensemble" / "recognizer.onnx")).metadata_props}
    own_meta = {p.key: p.value for p in onnx.load(str(run / "onnx" / "recognizer.onnx")).metadata_props}
    assert meta["members"] == "2" and own_meta["members"] == "1"


def _transfer_of_the_ensemble(tmp: Path, run: Path, member: Path, evaluation: Path, where: Path) -> None:
    """``scripts/transfer.py members=[...] eval_dir=DIR``: the ensemble scored on another mesh, its own accuracy
    column and its track fusion from the ensemble's evaluation, not the run's."""
    from prlearn.catalog import load_catalog
    from prlearn.tasks.transfer import run_transfer

    next(o for o in load_catalog() if o.name == "bennu").mesh.export(where / "bennu.obj")
    (where / "mine.yaml").write_text("include_builtin: false\nobjects:\n"
                                     "  - {name: bennu, kind: asteroid, mesh: bennu.obj}\n")
    cfg = composed("transfer", f"run_dir={run}", f"catalog.path={where / 'mine.yaml'}", f"paths.renders={tmp}/renders",
                   "images_per_object_per_bin=1", "progress=false", "tracks={}", f"members=[{member}]")
    with pytest.raises(PrlearnError, match=r"^eval_dir: an ensemble's transfer needs the ensemble's evaluation"):
        run_transfer(cfg, where / "transfer")
    report = run_transfer({**cfg, "eval_dir": str(evaluation)}, where / "transfer")
    own = json.loads((evaluation / "report.json").read_text())
    assert report["members"] == [str(member)]
    assert {(r["sensor"], r["own_test_accuracy"]) for r in report["accuracy_by_object"]} == {
        (r["sensor"], r["accuracy"]) for r in own["accuracy_by_object"] if r["object"] == "bennu"}
    fitted = json.loads((evaluation / "track_fusion.json").read_text())
    assert report["tracks"]["fusion"] == {"model": fitted["model"], "correlation": fitted["correlation"]}


def test_bad_ensemble_members_are_one_line_errors(smoke_run, tmp_path):
    import torch
    import yaml

    tmp, run, _ = smoke_run
    member = _member_copy(run, tmp_path, 1.0)
    out = {"renders": tmp / "renders", "out": tmp_path / "eval"}
    with pytest.raises(PrlearnError, match=r"^out: an ensemble's report needs a folder of its own"):
        run_evaluate(run, progress=False, renders=tmp / "renders", members=[str(member)])
    with pytest.raises(PrlearnError, match=r"^members: an ensemble is evaluated from its runs' checkpoints"):
        run_evaluate(run, source="onnx", progress=False, members=[str(member)], **out)
    with pytest.raises(PrlearnError, match=r"^members: /nowhere is not a training run"):
        run_evaluate(run, progress=False, members=["/nowhere"], **out)
    with pytest.raises(PrlearnError, match=r"^members: must be a list of run folders, got 'x'"):
        run_evaluate(run, progress=False, members="x", **out)
    with pytest.raises(PrlearnError, match=r"^members: .* is run_dir itself"):
        run_evaluate(run, progress=False, members=[str(run)], **out)
    for checkpoint in member.glob("bin*/checkpoints/best.ckpt"):  # the same objects, in another order
        state = torch.load(checkpoint, map_location="cpu", weights_only=True)
        state["hyper_parameters"]["class_names"] = list(reversed(state["hyper_parameters"]["class_names"]))
        torch.save(state, checkpoint)
    with pytest.raises(PrlearnError, match=r"^members: .*member was trained on \[.*the same objects in the same order"):
        run_evaluate(run, progress=False, members=[str(member)], **out)
    cfg = yaml.safe_load((member / "config.yaml").read_text())
    (member / "config.yaml").write_text(yaml.safe_dump({**cfg, "model": {**cfg["model"], "fc": [64, 32, 16]}}))
    with pytest.raises(PrlearnError, match=r"has another model config than the first run"):
        run_evaluate(run, progress=False, members=[str(member)], **out)
    cfg["bins"][0]["train_deg"] = [0.0, 40.0]
    (member / "config.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(PrlearnError, match=r"was trained on other phase bins than the first run"):
        run_evaluate(run, progress=False, members=[str(member)], **out)


def test_evaluate_overwrite_renders_the_test_only_sets_again_never_the_runs_own(smoke_run):
    """A track setting changed under the same set name is refused with a hint evaluate.py can follow, and followed."""
    import shutil

    tmp, run, _ = smoke_run
    renders = tmp / "renders_overwrite"
    shutil.copytree(tmp / "renders", renders)  # the other tests keep their sets as they were
    images = lambda name: {f: f.stat().st_mtime_ns for f in (renders / name).rglob("*.png")}  # noqa: E731
    own, novel_tracks = images("smoke"), images("smoke_novel_tracks")
    with pytest.raises(PrlearnError, match=r"^overwrite: must be true or false, got 'yes'"):
        run_evaluate(run, progress=False, renders=renders, overwrite="yes")
    with pytest.raises(PrlearnError, match=r"smoke_novel_tracks.*differs in: seed.*scripts/evaluate.py"):
        run_evaluate(run, progress=False, renders=renders, tracks={"novel_seed": 7007})
    report = run_evaluate(run, progress=False, renders=renders, tracks={"novel_seed": 7007}, overwrite=True)
    assert "seed: 7007" in (renders / "smoke_novel_tracks" / "config.yaml").read_text()
    assert 0.0 <= report["tracks"]["novelty_auroc"] <= 1.0
    assert images("smoke") == own  # the run's own images untouched
    redone = images("smoke_novel_tracks")
    assert redone.keys() == novel_tracks.keys() and all(redone[f] != novel_tracks[f] for f in redone)


def test_transfer_scores_the_run_on_a_user_catalog_of_its_objects(smoke_run):
    """The run's own Bennu exported in km, and a plain box in Eros' place: labels kept, images rendered like the run's."""
    import trimesh

    from prlearn.catalog import load_catalog
    from prlearn.tasks.transfer import run_transfer

    tmp, run, _ = smoke_run
    bennu = next(o for o in load_catalog() if o.name == "bennu").mesh.copy()
    bennu.apply_scale(1e-3)
    bennu.export(tmp / "bennu_km.obj")
    trimesh.creation.box([16000.0, 8000.0, 6000.0]).export(tmp / "box.stl")
    (tmp / "others.yaml").write_text("include_builtin: false\nobjects:\n"
                                     "  - {name: bennu, kind: asteroid, mesh: bennu_km.obj, units: km}\n"
                                     "  - {name: eros, kind: asteroid, mesh: box.stl}\n"
                                     "  - {name: didymos, kind: asteroid, mesh: box.stl}\n")
    cfg = composed("transfer", f"run_dir={run}", f"catalog.path={tmp / 'others.yaml'}", f"paths.renders={tmp}/renders",
                   "images_per_object_per_bin=8", "progress=false")
    out = tmp / "transfer"
    report = run_transfer(cfg, out)
    assert report["images"] == 2 * 5 * 8 * 2  # didymos is not one of the run's classes: left out
    by_object = {r["object"] for r in report["accuracy_by_object"]}
    assert by_object == {"bennu", "eros"} and (out / "by_object_and_bin.csv").is_file()
    for name in by_object:  # each object's own class among what it is taken for counts its correct images
        taken = {r["taken_for"]: r["count"] for r in report["taken_for"] if r["object"] == name}
        right = sum(r["accuracy"] * r["count"] for r in report["accuracy_by_object"] if r["object"] == name)
        assert 0 < sum(taken.values()) <= 2 * 5 * 8 and len(taken) <= 3
        assert taken.get(name, right) == pytest.approx(right)  # listed when among the three most frequent
    assert (out / "taken_for.csv").is_file()
    crisp = {r["object"]: r["accuracy"] for r in report["accuracy_by_object"] if r["sensor"] == "crisp"}
    own = {r["object"]: r["accuracy"] for r in json.loads((run / "eval" / "report.json").read_text())["accuracy_by_object"]
           if r["sensor"] == "crisp"}
    assert crisp["bennu"] >= own["bennu"] - 0.2  # the same surface, read through the loader: still Bennu
    assert {r["object"]: r["own_test_accuracy"] for r in report["accuracy_by_object"] if r["sensor"] == "crisp"} == {
        "bennu": own["bennu"], "eros": own["eros"]}
    assert 0.0 <= report["flagged_novel"] <= 1.0
    with pytest.raises(PrlearnError, match=r"objects: \['didymos'\] of .* among the run's classes"):
        run_transfer({**cfg, "objects": ["didymos"]}, out)
    trimesh.creation.box([12000.0, 8000.0, 6000.0]).export(tmp / "box.stl")  # the user edits a mesh ...
    refusal = r"differs in: catalog meshes of eros.*overwrite=true in scripts/render.py, scripts/transfer.py"
    with pytest.raises(PrlearnError, match=refusal):
        run_transfer(cfg, out)  # ... and is told, not given the old renders
    assert run_transfer({**cfg, "overwrite": True}, out)["images"] == report["images"]


def test_transfer_fuses_tracks_of_the_other_meshes_with_the_runs_fusion(smoke_run):
    """``tracks={}``: tracks of the user catalog's meshes, sampled like the run's, fused as its evaluation fitted."""
    import shutil

    from prlearn.catalog import load_catalog
    from prlearn.learn.track_evaluation import load_track_logits
    from prlearn.tasks.transfer import run_transfer

    tmp, run, _ = smoke_run
    bennu = next(o for o in load_catalog() if o.name == "bennu").mesh
    bennu.export(tmp / "bennu_again.obj")
    (tmp / "again.yaml").write_text("include_builtin: false\nobjects:\n"
                                    "  - {name: bennu, kind: asteroid, mesh: bennu_again.obj}\n")
    cfg = composed("transfer", f"run_dir={run}", f"catalog.path={tmp / 'again.yaml'}", f"paths.renders={tmp}/renders",
                   "images_per_object_per_bin=1", "progress=false", "tracks={}")
    refusal = r"^tracks: must be null or a mapping of tracks keys to change \(\{\}: the run's own\), got 'yes'$"
    with pytest.raises(PrlearnError, match=refusal):
        run_transfer({**cfg, "tracks": "yes"}, tmp / "transfer_tracks")
    unevaluated = tmp / "unevaluated"
    shutil.copytree(run, unevaluated, ignore=shutil.ignore_patterns("eval"))
    with pytest.raises(PrlearnError, match=r"track_fusion.json: missing; evaluate the run with its tracks first"):
        run_transfer({**cfg, "run_dir": str(unevaluated)}, tmp / "transfer_tracks")
    with pytest.raises(PrlearnError, match=r"nosuch.json: missing; evaluate the run with its tracks first"):
        run_transfer({**cfg, "fusion": str(tmp / "nosuch.json")}, tmp / "transfer_tracks")
    assert not (tmp / "renders" / "smoke_again").exists()  # refused before anything was rendered
    report = run_transfer({**cfg, "fusion": str(run / "eval" / "track_fusion.json")}, tmp / "transfer_tracks")
    tracks, fitted = report["tracks"], json.loads((run / "eval" / "track_fusion.json").read_text())
    assert tracks["tracks"] == 1 * 5 * 2 * 2  # 1 object x 5 bins x 2 tracks x 2 sensors, all of them test tracks
    assert tracks["fusion"] == {"model": fitted["model"], "correlation": fitted["correlation"]}
    assert len(tracks["accuracy_by_frames"]["all"]) == tracks["frames"] == 4
    (row,) = tracks["accuracy_by_object"]
    assert row["object"] == "bennu" and row["accuracy_single_frame"] == tracks["accuracy_by_frames"]["all"][0]
    assert row[f"accuracy_{tracks['frames_reported']}_frames"] == tracks["accuracy_by_frames"]["all"][-1]
    assert "again.yaml" in (tmp / "renders" / "smoke_again_tracks" / "config.yaml").read_text()
    assert (tmp / "transfer_tracks" / "tracks_accuracy_by_frames.csv").is_file()
    assert Path(tracks["figure"]) == tmp / "transfer_tracks" / "tracks_accuracy.png" and Path(tracks["figure"]).is_file()
    saved = load_track_logits(tmp / "transfer_tracks" / "track_logits.npz")["test"]  # for other fusion rules
    assert saved.logits.shape[:2] == (tracks["tracks"], 4) and set(saved.objects) == {"bennu"}
    assert tracks["novelty_score"] == fitted["novelty_score"] and 0.0 <= row["flagged_novel"] <= 1.0
    gated = tracks["decision_not_flagged"]  # the decision over the tracks the novelty gate lets pass
    assert gated is None or sum(gated["count_by_frames"]) <= sum(tracks["decision"]["count_by_frames"])
