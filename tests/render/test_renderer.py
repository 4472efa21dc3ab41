"""The renderers: camera model, agreement with Mitsuba's own integrator, reflectance, reproducibility."""

import numpy as np
import pytest

from prlearn.geometry.camera import PinholeCamera
from prlearn.render.dataset import centre_of_intensity, make_renderer
from prlearn.render.reference import ReferenceRenderer
from prlearn.render.variant import is_vectorized, use_variant
from prlearn.render.views import ViewBatch
from tests.conftest import sphere_object

CAM = PinholeCamera(width=32, height=32)


def _views(pos, sun, seeds=None, rot=None) -> ViewBatch:
    pos = np.atleast_2d(pos).astype(float)
    n = len(pos)
    rot = np.repeat(np.eye(3)[None], n, 0) if rot is None else rot
    seeds = np.arange(n, dtype=np.uint64) if seeds is None else np.asarray(seeds, dtype=np.uint64)
    return ViewBatch(rot, pos, np.atleast_2d(sun).astype(float), seeds)


def _renderer(variant, obj, spp):
    use_variant(variant)
    return make_renderer(obj, CAM, spp, variant)


def test_sphere_centroid_at_phase_zero_lands_on_projected_centre(variant, fast_spp):
    """A sphere lit from the camera (phase 0) is symmetric about its centre's projection."""
    render = _renderer(variant, sphere_object(), fast_spp * 4)
    # Range for a 16 px sphere, placed off-axis so that the projection is non-trivial.
    d = CAM.range_for_extent(1.0, 16.0)
    pos = np.array([[3.2, -2.7, 0.0], [0.0, 0.0, 0.0]]) * d / CAM.fx + [0, 0, d]
    views = _views(pos, -pos / np.linalg.norm(pos, axis=1, keepdims=True))
    coi = centre_of_intensity(render(views).radiance)
    np.testing.assert_allclose(coi, CAM.project(pos), atol=0.1)


def test_batched_renderer_agrees_with_mitsuba_direct_integrator(variant):
    if not is_vectorized(variant):
        pytest.skip("the batched renderer needs a vectorised variant (libLLVM or CUDA)")
    from prlearn.catalog import load_catalog

    galileo = load_catalog()[2]  # Galileo: foil and paint, its bus large in the frame (Voyager's boom shrinks it)
    use_variant(variant)
    rng = np.random.default_rng(3)
    from prlearn.render.views import ViewSampling, sample_view

    views = ViewBatch.concatenate([sample_view(rng, i, ViewSampling((20, 100), (20, 28)), CAM, galileo.bounding_radius_m)
                                   for i in range(6)])
    batched = make_renderer(galileo, CAM, 256, variant)(views)
    reference = ReferenceRenderer(galileo, CAM, 256).render(views)  # glints on foil need many samples
    flux_ratio = batched.radiance.sum((1, 2)) / reference.radiance.sum((1, 2))
    np.testing.assert_allclose(flux_ratio, 1.0, atol=0.02)
    np.testing.assert_allclose(batched.coverage.sum((1, 2)) / reference.coverage.sum((1, 2)), 1.0, atol=0.02)
    np.testing.assert_allclose(centre_of_intensity(batched.radiance), centre_of_intensity(reference.radiance),
                               atol=0.1)


def test_lommel_seeliger_sphere_brightness_law(variant, fast_spp):
    """At phase 0 a Lommel-Seeliger disc is flat: L = w/(8 pi) everywhere (mu0 = mu); a Lambert disc darkens to the limb."""
    d = CAM.range_for_extent(1.0, 24.0)
    views = _views([0.0, 0.0, d], [0.0, 0.0, -1.0])
    ls = _renderer(variant, sphere_object("regolith"), fast_spp)(views)
    uu, vv = np.meshgrid(np.arange(CAM.width) - CAM.cx, np.arange(CAM.height) - CAM.cy)
    centre = ls.radiance[0][np.hypot(uu, vv) < 6.0]  # inside half the disc radius (12 px)
    np.testing.assert_allclose(centre, 0.5 / (8 * np.pi), rtol=1e-3)
    lam = _renderer(variant, sphere_object("lambert"), fast_spp)(views).radiance[0]
    assert lam[16, 16] > 1.5 * lam[16, 16 + 10]  # limb darkening for Lambert only
    np.testing.assert_allclose(lam[16, 16], 0.5 / np.pi, rtol=2e-2)


def test_subset_renders_bit_identically(variant, fast_spp):
    """An image depends only on its own view and seed, not on the other views of its pass."""
    render = _renderer(variant, sphere_object("lambert", subdivisions=3), fast_spp)
    d = CAM.range_for_extent(1.0, 12.0)
    pos = np.array([[0.0, 0.0, d], [1e-3 * d, 0.0, d], [0.0, -1e-3 * d, d]])
    sun = np.array([[1.0, 0.0, -1.0], [0.0, 1.0, -1.0], [-1.0, 0.0, 0.0]]) / np.sqrt([2, 2, 1])[:, None]
    views = _views(pos, sun, seeds=[11, 22, 33])
    all_three = render(views).radiance
    alone = render(views[1:2]).radiance
    np.testing.assert_array_equal(all_three[1], alone[0])
    np.testing.assert_array_equal(all_three, render(views).radiance)


@pytest.mark.parametrize("material", ["regolith", "lambert"])
def test_an_inside_out_surface_renders_black_one_sided_and_like_the_sphere_two_sided(variant, fast_spp, material):
    """One-sided BSDFs see nothing of a sphere with inward normals; ``two_sided`` renders it as the outward one."""
    import dataclasses

    d = CAM.range_for_extent(1.0, 16.0)
    views = _views([0.0, 0.0, d], [0.5, 0.0, -np.sqrt(0.75)])
    outward = sphere_object(material, subdivisions=3)
    mesh = outward.mesh.copy()
    mesh.invert()
    inward = dataclasses.replace(outward, mesh=mesh)
    reference = _renderer(variant, outward, fast_spp)(views)
    assert _renderer(variant, inward, fast_spp)(views).radiance.max() == 0.0
    two_sided = _renderer(variant, dataclasses.replace(inward, two_sided=True), fast_spp)(views)
    np.testing.assert_allclose(two_sided.radiance.sum(), reference.radiance.sum(), rtol=1e-4)
    np.testing.assert_allclose(two_sided.coverage, reference.coverage)


def test_reference_coverage_counts_either_side_of_a_face(variant):
    """The reference renderer's coverage is the same for an outward and an inside-out two-sided sphere."""
    import dataclasses

    d = CAM.range_for_extent(1.0, 12.0)
    views = _views([0.0, 0.0, d], [0.0, 0.0, -1.0])
    use_variant(variant)
    outward = sphere_object("lambert", subdivisions=3)
    mesh = outward.mesh.copy()
    mesh.invert()
    inward = dataclasses.replace(outward, mesh=mesh, two_sided=True)
    a, b = (ReferenceRenderer(o, CAM, 16).render(views).coverage for o in (outward, inward))
    np.testing.assert_allclose(a, b, atol=1e-6)
    assert 0.9 * np.pi * 36 < a.sum() < 1.1 * np.pi * 36  # a disc of 6 px radius


def test_rays_go_to_each_views_square_around_its_bounding_sphere_row_by_row():
    from prlearn.render.raycast import footprint_pixels

    d = CAM.range_for_extent(1.0, 10.0)
    pos = np.array([[0.0, 0.0, d], [0.3 * d, -0.3 * d, d], [0.0, 0.0, d / 8]])  # centred, at a corner, larger than the frame
    views = _views(pos, [[0.0, 0.0, -1.0]] * 3)
    view_idx, pixels = footprint_pixels(CAM, views, 0.5)
    centre = CAM.project(views.pos_cam)
    radius = CAM.extent_px(0.5, np.linalg.norm(views.pos_cam, axis=1)) / 2.0 + 1.5
    np.testing.assert_array_equal(np.unique(view_idx), [0, 1, 2])
    assert np.all(np.diff(view_idx) >= 0)  # views in order
    for i in range(3):
        mine = pixels[view_idx == i]
        assert np.all(np.diff(mine) > 0)  # row-major, each pixel once
        u, v = mine % CAM.width, mine // CAM.width
        lo = np.clip(np.floor(centre[i] - radius[i]), 0, CAM.width - 1)
        hi = np.clip(np.ceil(centre[i] + radius[i]), 0, CAM.width - 1)
        assert (u.min(), v.min(), u.max(), v.max()) == (lo[0], lo[1], hi[0], hi[1])
        assert len(mine) == (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1)
    assert len(pixels[view_idx == 2]) == CAM.width * CAM.height  # clipped to the frame
