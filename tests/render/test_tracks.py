"""Rendered tracks: their stored ground truth agrees with itself, frames re-render alone, bad settings fail early."""

import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.geometry.phase import phase_angle
from prlearn.geometry.rotations import quat_to_matrix
from prlearn.render import render_dataset
from prlearn.render.dataset import plan
from prlearn.render.store import StoredDataset
from prlearn.render.tracks import TrackSampling, draw_track, spin_from_attitudes

SAMPLING = TrackSampling(frames=5, frame_interval_s=2.0, spin_rate_deg_s=(1.0, 6.0), extent_growth=(1.2, 1.5),
                         phase_rate_deg_s=0.5)


@pytest.fixture
def tracks(tiny_spec):
    spec = tiny_spec(name="tracks", images_per_object_per_bin=3, split_fractions=(0.0, 1 / 3, 2 / 3),
                     tracks=SAMPLING, batch_size=7)
    render_dataset(spec, progress=False)
    return spec, StoredDataset.open(spec.path)


def _each_track(manifest):
    keys = np.stack([manifest["object"], manifest["bin"].astype(str), manifest["split"], manifest["track"].astype(str)], 1)
    for key in np.unique(keys, axis=0):
        rows = np.flatnonzero((keys == key).all(axis=1))
        yield rows[np.argsort(manifest["frame"][rows])]


def test_a_track_dataset_holds_whole_tracks_of_every_object_bin_and_split(tracks):
    spec, store = tracks
    m = store.manifest
    assert len(m) == 2 * 2 * 3 * SAMPLING.frames  # objects x bins x tracks x frames
    assert set(m["split"]) == {"val", "test"}
    for rows in _each_track(m):
        assert m["frame"][rows].tolist() == list(range(SAMPLING.frames))
        assert np.allclose(m["time_s"][rows], np.arange(SAMPLING.frames) * SAMPLING.frame_interval_s)


def test_spin_rate_and_axis_recomputed_from_consecutive_quaternions_match_the_stored_truth(tracks):
    _, store = tracks
    m = store.manifest
    for rows in _each_track(m):
        q = np.stack([m[f"q_{a}"][rows] for a in "wxyz"], axis=1)
        axes, rates = spin_from_attitudes(quat_to_matrix(q), SAMPLING.frame_interval_s)
        truth_axis = np.array([m[f"spin_axis_{a}"][rows[0]] for a in "xyz"])
        assert np.allclose(rates, m["spin_rate_deg_s"][rows[0]], atol=1e-6)
        assert 1.0 <= rates[0] <= 6.0
        assert np.allclose(axes, truth_axis, atol=1e-6)


def test_phase_angle_of_each_frame_recomputed_from_the_stored_geometry(tracks):
    spec, store = tracks
    m = store.manifest
    sun = np.stack([m[f"sun_{a}"] for a in "xyz"], axis=1)
    pos = np.stack([m[f"pos_{a}"] for a in "xyz"], axis=1)
    assert np.allclose(np.degrees(phase_angle(sun, -pos)), m["phase_deg"], atol=1e-9)
    for rows in _each_track(m):
        b = spec.bins[m["bin"][rows[0]]]
        phase = m["phase_deg"][rows]
        assert b.operational_deg[0] <= phase.min() and phase.max() <= b.operational_deg[1]  # every split routes
        drift = np.diff(phase) / SAMPLING.frame_interval_s
        assert np.abs(drift).max() <= SAMPLING.phase_rate_deg_s + 1e-9
        assert np.allclose(drift, drift[0], atol=1e-3)  # a slow, steady drift


def test_an_approach_closes_the_range_and_keeps_the_object_in_place(tracks):
    _, store = tracks
    m = store.manifest
    for rows in _each_track(m):
        assert np.all(np.diff(m["range_m"][rows]) < 0)
        growth = m["extent_px"][rows[-1]] / m["extent_px"][rows[0]]
        assert 1.2 - 1e-6 <= growth <= 1.5 + 1e-6
        assert np.ptp(m["center_u"][rows]) < 1e-6 and np.ptp(m["center_v"][rows]) < 1e-6


def test_a_frame_re_renders_alone_from_its_manifest_row(tracks):
    from prlearn.catalog import load_catalog, select_objects
    from prlearn.render.dataset import make_renderer

    spec, store = tracks
    m = store.manifest
    i = int(np.flatnonzero((m["frame"] == 3) & (m["split"] == "test"))[0])
    obj = select_objects(load_catalog(), [str(m["object"][i])])[0]
    track = draw_track(int(m["track_seed"][i]), spec.tracks, spec.bins[m["bin"][i]].operational_deg, spec.extent_px,
                       spec.max_offset_px, spec.camera, obj.bounding_radius_m)
    assert int(track.views.seeds[3]) == int(m["seed"][i])
    alone = make_renderer(obj, spec.camera, spec.spp, store.config["variant"])(track.views[3:4])
    stored = store.read("clean", m["file"][i]) / 65535.0
    assert np.abs(alone.radiance[0] / alone.radiance[0].max() - stored).max() < 1.0 / 65535 + 1e-6


def test_chunks_never_split_a_track(tiny_spec):
    from prlearn.catalog import load_catalog, select_objects

    spec = tiny_spec(images_per_object_per_bin=3, split_fractions=(0.0, 1 / 3, 2 / 3), tracks=SAMPLING)
    catalog = select_objects(load_catalog(), list(spec.objects))
    for size in (1, 4, 7, 11):
        for chunk in plan(spec, catalog, size):
            index = np.array([i for *_, i in chunk]).reshape(-1, SAMPLING.frames)  # raises unless whole tracks
            assert (index % SAMPLING.frames == np.arange(SAMPLING.frames)).all()
            assert (index // SAMPLING.frames == index[:, :1] // SAMPLING.frames).all()


def test_a_dataset_of_views_locks_no_tracks_entry_so_its_existing_lock_still_matches(tiny_spec):
    assert "tracks" not in tiny_spec().lock()
    assert tiny_spec(tracks=SAMPLING).lock()["tracks"]["frames"] == SAMPLING.frames


def test_settings_a_track_cannot_meet_are_one_line_errors(tiny_spec):
    with pytest.raises(PrlearnError, match="tracks.phase_rate_deg_s.*bin 0"):
        tiny_spec(tracks=TrackSampling(frames=50, phase_rate_deg_s=1.0))  # 49 deg of drift in a 30 deg bin
    with pytest.raises(PrlearnError, match="tracks.extent_growth"):
        tiny_spec(tracks=TrackSampling(extent_growth=(1.0, 3.0)))  # extents 8-16 px
    with pytest.raises(PrlearnError, match="tracks.frames"):
        TrackSampling(frames=0)
    with pytest.raises(PrlearnError, match="tracks.spin_rate_deg_s"):
        TrackSampling(spin_rate_deg_s=(5.0, 1.0))


def test_a_track_with_an_unlit_frame_is_drawn_again_whole(tiny_spec):
    """Dawn at 108-134 deg phase: some frames see only its shadowed side; such a track is redrawn as a whole."""
    from prlearn.geometry.phase import PhaseBin
    from prlearn.render.dataset import image_seed

    spec = tiny_spec(name="lit_tracks", objects=("dawn",), images_per_object_per_bin=12,
                     split_fractions=(0.0, 0.0, 1.0), bins=(PhaseBin(0, (104.0, 138.0), (108.0, 134.0)),),
                     tracks=TrackSampling(frames=4, phase_rate_deg_s=0.0))
    report = render_dataset(spec, progress=False)
    m = StoredDataset.open(spec.path).manifest
    assert report.redrawn > 0 and (m["radiance_peak"] > 0).all()
    redrawn = 0
    for rows in _each_track(m):
        assert len(set(m["track_seed"][rows].tolist())) == 1  # one seed for the whole track, redrawn or not
        seed = int(m["track_seed"][rows[0]])
        if seed == image_seed(spec.seed, "dawn", 0, "test", int(m["track"][rows[0]])):
            continue
        redrawn += 1  # its every frame is the redrawn track's, not a mix of two draws
        track = draw_track(seed, spec.tracks, spec.bins[0].operational_deg, spec.extent_px, spec.max_offset_px,
                           spec.camera, float(m["bounding_radius_m"][rows[0]]))
        assert np.allclose(track.views.pos_cam, np.stack([m[f"pos_{a}"][rows] for a in "xyz"], axis=1))
        assert [int(s) for s in track.views.seeds] == [int(s) for s in m["seed"][rows]]
    assert redrawn > 0
