import numpy as np

from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import phase_angle, sun_direction_at_phase
from prlearn.geometry.rotations import random_rotations
from prlearn.render.views import ViewBatch, ViewSampling, sample_view, sample_views

CAM = PinholeCamera()


def _one_view_as_first_rendered(seed: int, sampling: ViewSampling, radius_m: float):
    """The view geometry as the renderer computed it before views were sampled in batches (scalars, one view)."""
    rng = np.random.default_rng(seed)
    r = random_rotations(rng, 1)[0]
    extent = rng.uniform(*sampling.extent_px)
    room = max(0.0, min(CAM.width, CAM.height) / 2.0 - extent / 2.0 - 1.0)
    offset = rng.uniform(-1.0, 1.0, 2) * min(sampling.max_offset_px, room)
    ray = CAM.pixel_rays(np.array(CAM.cx + offset[0]), np.array(CAM.cy + offset[1]))
    pos = ray * CAM.range_for_extent(radius_m, extent)
    sun = sun_direction_at_phase(-pos, np.radians(rng.uniform(*sampling.phase_deg)), rng.uniform(0.0, 2 * np.pi))
    return r, pos, sun


def test_batched_view_sampling_gives_the_views_datasets_were_rendered_with_bit_for_bit():
    """Any image of an existing dataset re-renders to the same bytes: every view exactly as drawn alone from its seed."""
    seeds = [int(s) for s in np.random.default_rng(0).integers(0, 2**63, 2000)]
    samplings = [ViewSampling((0.0, 34.0), (8.0, 48.0)) if i % 3 else ViewSampling((104.0, 138.0), (40.0, 60.0), 6.0)
                 for i in range(2000)]
    batch = sample_views(seeds, samplings, CAM, 3.7)
    reference = [_one_view_as_first_rendered(s, m, 3.7) for s, m in zip(seeds, samplings)]
    for k, field in enumerate(("r_cam_obj", "pos_cam", "sun_cam")):
        assert np.array_equal(getattr(batch, field), np.stack([ref[k] for ref in reference])), field
    alone = ViewBatch.concatenate([sample_view(np.random.default_rng(s), s, m, CAM, 3.7) for s, m in zip(seeds, samplings)])
    assert np.array_equal(alone.pos_cam, batch.pos_cam) and np.array_equal(alone.seeds, np.array(seeds, dtype=np.uint64))


def test_sampled_views_respect_their_ranges():
    seeds = list(range(200))
    sampling = ViewSampling((104.0, 138.0), (20.0, 30.0))
    views = sample_views(seeds, [sampling] * 200, CAM, 2.0)
    phase = np.degrees(phase_angle(views.sun_cam, -views.pos_cam))
    assert phase.min() >= 104.0 and phase.max() <= 138.0
    extent = CAM.extent_px(2.0, np.linalg.norm(views.pos_cam, axis=1))
    assert extent.min() >= 20.0 - 1e-9 and extent.max() <= 30.0 + 1e-9  # the range sets the drawn extent
    np.testing.assert_allclose(np.linalg.det(views.r_cam_obj), 1.0, atol=1e-12)
