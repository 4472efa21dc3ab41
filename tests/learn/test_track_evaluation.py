"""Track evaluation: frames regrouped into tracks in order, and the tables built from fused tracks."""

import numpy as np
import pytest

from prlearn.learn.fusion import TrackFusion
from prlearn.learn.track_evaluation import (
    TrackLogits,
    accuracy_by_frames,
    accuracy_by_lit_radius,
    accuracy_by_motion,
    frames_to_decision,
    load_track_frames,
    novelty,
    track_logits,
)
from prlearn.render import render_dataset
from prlearn.render.store import StoredDataset
from prlearn.render.tracks import TrackSampling


def test_frames_come_back_as_tracks_in_frame_order(tiny_spec):
    spec = tiny_spec(name="tracks", images_per_object_per_bin=2, split_fractions=(0.0, 0.5, 0.5),
                     tracks=TrackSampling(frames=4, phase_rate_deg_s=0.5), batch_size=6)
    render_dataset(spec, progress=False)
    m = StoredDataset.open(spec.path).manifest

    def predict(images, phase_deg):  # logits that carry the frame's phase angle and the image's total
        return np.stack([phase_deg, images.sum(axis=(1, 2, 3)), np.zeros(len(images))], axis=1)

    classes = ("bennu", "voyager", "other")
    def logits_of(data, what):  # in batches of 5, as the evaluation batches
        return np.concatenate([predict(data.unit_images(np.arange(i, min(i + 5, len(data)))),
                                       data.phase_deg[i:i + 5].astype(np.float32)) for i in range(0, len(data), 5)])

    tracks = track_logits(logits_of, load_track_frames(spec.path, "test", ("crisp", "blurry"), classes))
    assert tracks.logits.shape == (2 * 2 * 1 * 2, 4, 3)  # sensors x objects x bins x test tracks, frames, classes
    assert sorted(set(tracks.sensors)) == ["blurry", "crisp"]
    for k in range(len(tracks)):
        rows = np.flatnonzero((m["split"] == "test") & (m["object"] == tracks.objects[k]) & (m["bin"] == tracks.bins[k]))
        rows = rows[np.argsort(m["frame"][rows])]
        assert np.allclose(tracks.logits[k, :, 0], m["phase_deg"][rows], atol=1e-4)  # float32 through predict
        assert tracks.labels[k] == classes.index(tracks.objects[k])
        assert tracks.extent_px[k] == pytest.approx(m["extent_px"][rows[0]])
        assert tracks.spin_rate_deg_s[k] == pytest.approx(m["spin_rate_deg_s"][rows[0]])


def _tracks(labels, logits, bins):
    n = len(labels)
    return TrackLogits(np.asarray(logits, float), np.asarray(labels), np.asarray(bins), np.array(["x"] * n),
                       np.array(["crisp"] * n), np.linspace(8, 40, n), np.linspace(0.5, 5, n))


def test_accuracy_and_decision_tables_count_the_fused_tracks():
    strong, weak_wrong = [4.0, 0.0, 0.0], [0.0, 0.6, 0.0]
    tracks = _tracks([0, 0], [[weak_wrong, strong, strong], [strong, strong, strong]], [0, 1])
    fusion = TrackFusion(0.0)
    by = accuracy_by_frames(fusion, tracks)
    assert by["0"] == [0.0, 1.0, 1.0] and by["1"] == [1.0, 1.0, 1.0] and by["all"] == [0.5, 1.0, 1.0]
    post = fusion.posterior(tracks.logits).max(axis=-1)
    decision = frames_to_decision(fusion, tracks, 0.01)
    first = [int(np.flatnonzero(p >= 0.99)[0]) + 1 for p in post]
    assert decision["count_by_frames"] == np.bincount(first, minlength=4)[1:].tolist()
    assert decision["decided_share"] == 1.0 and decision["error_rate_of_decisions"] == 0.0
    motion = accuracy_by_motion(fusion, tracks, 1)  # extents 8 and 40 px, spins 0.5 and 5 deg/s
    assert [(r["tracks"], r["accuracy_1_frames"]) for r in motion["extent_px"]] == [(1, 0.0), (1, 1.0)]
    assert motion["spin_rate_deg_s"][0]["accuracy_single_frame"] == pytest.approx(2 / 3)


def test_tracks_split_by_their_median_lit_radius_over_the_fused_frames():
    strong, wrong = [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]
    tracks = _tracks([0, 0, 0], [[strong] * 3, [wrong] * 3, [strong] * 3], [0, 0, 1])
    radius = np.array([[4.0, 4.0, 0.5], [1.0, 5.0, 1.0], [2.0, 2.0, 9.0]])  # medians over 2 frames: 4, 3, 2
    rows = accuracy_by_lit_radius(TrackFusion(0.0), tracks, radius, frames=2)
    assert [(r["bin"], r["resolved"], r["tracks"], r["accuracy_2_frames"]) for r in rows] == [
        (0, True, 2, 0.5), (1, False, 1, 1.0)]


def test_novel_tracks_whose_frames_disagree_score_above_consistent_known_tracks():
    rng = np.random.default_rng(3)
    def consistent(n):  # noqa: E306 (each frame confident, all on the track's class)
        labels = rng.integers(0, 5, n)
        return labels, 3.0 * np.eye(5)[labels][:, None, :] + rng.normal(size=(n, 10, 5))
    def scattered(n):  # noqa: E306 (each frame confident, on a different class each time)
        return 3.0 * np.eye(5)[rng.integers(0, 5, (n, 10))] + rng.normal(size=(n, 10, 5))
    val = _tracks(*consistent(200), bins=rng.integers(0, 2, 200))
    known = _tracks(*consistent(200), bins=rng.integers(0, 2, 200))
    novel = _tracks(np.full(100, -1), scattered(100), bins=rng.integers(0, 2, 100))
    result = novelty(TrackFusion(0.0), val, known, novel, frames=10)
    assert result["track_nll"]["auroc"] > 0.99 and result["track_nll_per_bin"]["auroc"] > 0.99
    assert result["energy"]["auroc"] == pytest.approx(0.5, abs=0.1)  # each frame alone looks as sure as a known one
    assert set(result["energy_per_bin"]) == {"auroc", "rejected_at_95_recall", "auroc_by_object"}


def test_track_logits_saved_for_other_fusion_rules_load_back_unchanged(tmp_path):
    from prlearn.learn.track_evaluation import load_track_logits, save_track_logits

    rng = np.random.default_rng(4)
    sets = {name: _tracks(rng.integers(0, 3, 4), rng.normal(size=(4, 5, 3)), rng.integers(0, 5, 4))
            for name in ("val", "test", "novel")}
    save_track_logits(tmp_path / "track_logits.npz", sets)
    loaded = load_track_logits(tmp_path / "track_logits.npz")
    assert set(loaded) == set(sets)
    for name, tracks in sets.items():
        for field in ("logits", "labels", "bins", "objects", "sensors", "extent_px", "spin_rate_deg_s"):
            assert np.array_equal(getattr(loaded[name], field), getattr(tracks, field))


def test_the_fitted_novelty_gate_flags_a_track_above_its_bins_threshold(tmp_path):
    import json

    from prlearn.errors import PrlearnError
    from prlearn.learn.fusion import FittedFusion

    fit = {"model": "ar1", "correlation": 0.5, "threshold": 0.99, "novelty_score": "track_nll", "frames": 2,
           "novelty_threshold_at_95_recall_by_bin": [0.5, 2.0]}
    (tmp_path / "track_fusion.json").write_text(json.dumps(fit))
    fitted = FittedFusion.read(tmp_path / "track_fusion.json")
    fusion, gate = fitted.fusion, fitted.gate
    assert (fusion.model, fusion.correlation, fitted.threshold, gate.frames) == ("ar1", 0.5, 0.99, 2)
    sure, unsure = [6.0, 0.0, 0.0], [0.0, 0.0, 0.0]  # track_nll after two frames: ~0.005 / ln 3 = 1.10
    tracks = _tracks([0, 0, 0], [[sure, sure, unsure], [unsure, unsure, sure], [unsure, unsure, sure]], [0, 0, 1])
    assert gate.flags(fusion, tracks.logits, tracks.bins).tolist() == [False, True, False]  # bin 1's threshold: 2
    two = tracks.subset(np.array([1, 2]))
    assert gate.flags(fusion, two.logits, two.bins).tolist() == [True, False]
    running = fusion.start()  # the same gate on a track fused frame by frame, as in flight
    for frame in tracks.logits[1, :2]:
        running.update(frame)
    assert gate.is_novel(running.novelty, 0) and not gate.is_novel(running.novelty, 1)
    (tmp_path / "old.json").write_text(json.dumps({"model": "ar1", "correlation": 0.5}))
    with pytest.raises(PrlearnError, match=r"old.json: missing \['threshold', 'novelty_score', .*evaluate the run again"):
        FittedFusion.read(tmp_path / "old.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(PrlearnError, match=r"bad.json: not a fitted fusion"):
        FittedFusion.read(tmp_path / "bad.json")
