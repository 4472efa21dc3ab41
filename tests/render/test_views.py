import numpy as np

from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import phase_angle
from prlearn.render.views import ViewBatch, ViewSampling, sample_view, sample_views

CAM = PinholeCamera()


def test_batched_view_sampling_matches_one_view_at_a_time_bit_for_bit():
    """Datasets re-render image for image: the batch must give every view exactly as drawn alone from its seed."""
    seeds = [int(s) for s in np.random.default_rng(0).integers(0, 2**63, 300)]
    samplings = [ViewSampling((0.0, 34.0), (8.0, 48.0)) if i % 3 else ViewSampling((104.0, 138.0), (40.0, 60.0), 6.0)
                 for i in range(300)]
    batch = sample_views(seeds, samplings, CAM, 3.7)
    alone = ViewBatch.concatenate([sample_view(np.random.default_rng(s), s, m, CAM, 3.7) for s, m in zip(seeds, samplings)])
    for field in ("r_cam_obj", "pos_cam", "sun_cam", "seeds"):
        assert np.array_equal(getattr(batch, field), getattr(alone, field)), field


def test_sampled_views_respect_their_ranges():
    seeds = list(range(200))
    sampling = ViewSampling((104.0, 138.0), (20.0, 30.0))
    views = sample_views(seeds, [sampling] * 200, CAM, 2.0)
    phase = np.degrees(phase_angle(views.sun_cam, -views.pos_cam))
    assert phase.min() >= 104.0 and phase.max() <= 138.0
    extent = CAM.extent_px(2.0, np.linalg.norm(views.pos_cam, axis=1))
    assert extent.min() >= 20.0 - 1e-9 and extent.max() <= 30.0 + 1e-9  # the range sets the drawn extent
    np.testing.assert_allclose(np.linalg.det(views.r_cam_obj), 1.0, atol=1e-12)
