"""Scale-space ladder, DoG extrema of known bumps, Harris3D on a cube, repeatability metrics, keypoint files."""

import numpy as np
import pytest
import trimesh

from prlearn.errors import PrlearnError
from prlearn.keypoints import DogConfig, Keypoints, ScaleSpaceConfig, build_scale_space, detect, harris3d, harris3d_mesh
from prlearn.keypoints.repeatability import ball_overlap_ratio, repeatability
from prlearn.mesh import clean_mesh, laplacian, mean_edge_length


@pytest.fixture(scope="module")
def sphere():
    m = trimesh.creation.icosphere(subdivisions=5)
    return np.asarray(m.vertices), np.asarray(m.faces)


@pytest.fixture(scope="module")
def cube():
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    v, f = trimesh.remesh.subdivide_to_size(box.vertices, box.faces, 0.05)
    v, f, _ = clean_mesh(v, f)
    return v, f


def test_seed_ladder_times_and_solvers(sphere):
    config = ScaleSpaceConfig(levels_per_octave=3, octaves=2)
    edge = mean_edge_length(*sphere)
    times = config.times(edge, radius=1.0)
    assert len(times) == 7
    np.testing.assert_allclose(times[1:] / times[:-1], 2 ** (2 / 3))
    assert times[0] == pytest.approx(edge**2 / 2)  # sigma_0 = one mean edge, t = sigma^2 / 2
    stiffness, mass = laplacian(*sphere, "cotangent")
    signal = np.random.default_rng(0).normal(size=len(sphere[0]))
    cg = build_scale_space(stiffness, mass, signal, times, "cg", rtol=1e-8)
    lu = build_scale_space(stiffness, mass, signal, times, "lu")
    np.testing.assert_allclose(cg.levels, lu.levels, atol=1e-6)
    np.testing.assert_allclose(cg.sigmas, np.sqrt(2 * times))
    areas = mass.diagonal()
    np.testing.assert_allclose(lu.levels @ areas, signal @ areas, rtol=1e-10)  # heat is conserved
    np.testing.assert_allclose(cg.levels @ areas, signal @ areas, rtol=1e-6)   # (to the CG tolerance)
    assert np.all(np.diff(np.ptp(cg.levels, axis=1)) < 0)                      # and spreads out
    default = build_scale_space(stiffness, mass, signal, times)  # CG at its default tolerance, 1e-6
    assert np.abs(default.levels - lu.levels).max() < 1e-4 * np.abs(signal).max()


def test_cg_that_does_not_converge_falls_back_to_lu(sphere, monkeypatch, caplog):
    import prlearn.keypoints.scale_space as scale_space

    stiffness, mass = laplacian(*sphere, "cotangent")
    signal = np.random.default_rng(0).normal(size=len(sphere[0]))
    times = ScaleSpaceConfig().times(mean_edge_length(*sphere), 1.0)
    monkeypatch.setattr(scale_space, "CG_MAX_ITERATIONS", 1)
    with caplog.at_level("INFO"):
        space = build_scale_space(stiffness, mass, signal, times, "cg")
    lu = build_scale_space(stiffness, mass, signal, times, "lu")
    assert -1 in space.iterations and "sparse LU" in caplog.text
    first = space.iterations.index(-1)
    assert set(space.iterations[first:]) == {-1} and caplog.text.count("did not converge") == 1  # CG tried once
    np.testing.assert_allclose(space.levels[first:], lu.levels[first:], atol=1e-8)


def test_a_stiffness_without_a_stored_diagonal_entry_diffuses_the_same(sphere):
    """M + dt L is written into L's pattern when L stores its whole diagonal, and added as matrices when not."""
    from scipy import sparse

    stiffness, mass = laplacian(*sphere, "cotangent")
    stored = sparse.csr_matrix(stiffness, copy=True)
    stored[0, 0] = 0.0  # an explicit zero: still stored
    missing = stored.copy()
    missing.eliminate_zeros()  # the same matrix with that entry left out of storage
    assert stored.nnz == missing.nnz + 1
    signal = np.random.default_rng(3).normal(size=len(sphere[0]))
    times = ScaleSpaceConfig().times(mean_edge_length(*sphere), 1.0)
    np.testing.assert_allclose(build_scale_space(missing, mass, signal, times, "lu").levels,
                               build_scale_space(stored, mass, signal, times, "lu").levels, atol=1e-10)


def test_object_ladder_spans_the_object_and_is_shared_across_resolutions():
    config = ScaleSpaceConfig()
    coarse, fine = config.sigmas(mean_edge=0.04, radius=2.0), config.sigmas(mean_edge=0.01, radius=2.0)
    assert coarse[-1] == fine[-1] == pytest.approx(1.0)  # the top is half the radius whatever the resolution
    np.testing.assert_allclose(fine[-len(coarse):], coarse)  # the coarse mesh's levels are the fine mesh's top levels
    assert coarse[0] >= 0.04 and fine[0] >= 0.02 * 2.0  # no finer than an edge, nor than 2 % of the radius
    np.testing.assert_allclose(fine[1:] / fine[:-1], 2 ** (1 / 3))
    np.testing.assert_allclose(config.times(0.01, 2.0), fine**2 / 2)
    with pytest.raises(PrlearnError, match="too coarse"):
        config.sigmas(mean_edge=0.5, radius=1.0)


def _bumpy_sphere(subdivisions: int, centres: np.ndarray, widths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A unit icosphere with Gaussian bumps of height 0.3 x width (geometry, not a signal)."""
    m = trimesh.creation.icosphere(subdivisions=subdivisions)
    d = np.asarray(m.vertices)
    angle = np.arccos(np.clip(d @ centres.T, -1, 1))
    return d * (1 + (0.3 * widths * np.exp(-0.5 * (angle / widths) ** 2)).sum(axis=1))[:, None], np.asarray(m.faces)


@pytest.mark.parametrize("operator", ["mesh", "cotangent"])
def test_geometric_bumps_have_one_keypoint_each_at_a_scale_independent_of_the_triangulation(operator):
    centres = np.eye(3)
    widths = np.array([0.1, 0.2, 0.4])
    scales = {}
    for subdivisions in (5, 6):  # 10,242 and 40,962 vertices
        v, f = _bumpy_sphere(subdivisions, centres, widths)
        kp = detect(v, f, operator)
        directions = kp.positions / np.linalg.norm(kp.positions, axis=1, keepdims=True)
        for c, w in zip(centres, widths):
            near = np.flatnonzero(np.linalg.norm(directions - c, axis=1) < w)
            assert len(near) == 1, f"{len(v)} vertices: {len(near)} keypoints on the bump of width {w}"
            scales[subdivisions, w] = kp.scales[near[0]]
    for sub in (5, 6):
        assert scales[sub, 0.1] < scales[sub, 0.2] < scales[sub, 0.4], "scales ordered like the widths"
    for w in widths:
        assert abs(scales[5, w] / scales[6, w] - 1) <= 0.3, f"width {w}: {scales[5, w]:.3f} vs {scales[6, w]:.3f}"


@pytest.mark.parametrize("edge_ratio", [None, 10.0])
def test_dog_finds_each_bump_at_its_scale(sphere, edge_ratio):
    v, f = sphere
    centres = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    widths = np.array([0.08, 0.16, 0.32])  # standard deviations on the unit sphere (lengths)
    angle = np.arccos(np.clip(v @ centres.T, -1, 1))
    signal = np.exp(-0.5 * (angle / widths) ** 2).sum(axis=1)
    kp = detect(v, f, "cotangent", signal, ScaleSpaceConfig(levels_per_octave=3, octaves=4),
                DogConfig(contrast=0.2, edge_ratio=edge_ratio))  # round bumps pass the edge filter
    for c, w in zip(centres, widths):
        near = np.linalg.norm(kp.positions - c, axis=1) < w / 2
        assert near.any(), f"no keypoint at the bump of width {w}"
        best = np.argmax(np.abs(kp.responses) * near)
        assert w / 2 ** (2 / 3) <= kp.scales[best] <= w * 2 ** (2 / 3), (w, kp.scales[best])


def test_edge_filter_rejects_a_ridge(sphere):
    v, f = sphere
    ridge = np.exp(-0.5 * (v[:, 2] / 0.1) ** 2) * (1 + 0.05 * v[:, 0])  # a band around the equator
    loose = detect(v, f, "cotangent", ridge, dog=DogConfig(contrast=0.1))
    strict = detect(v, f, "cotangent", ridge, dog=DogConfig(contrast=0.1, edge_ratio=10.0))
    assert len(loose) > 0 and len(strict) < len(loose) / 2


def test_detect_defaults_to_mean_curvature_and_returns_lengths():
    m = trimesh.creation.icosphere(subdivisions=4)
    rng = np.random.default_rng(1)
    v = m.vertices * (1 + 0.05 * rng.normal(size=(len(m.vertices), 1)))
    kp = detect(v, m.faces, "mesh")
    assert len(kp) > 0 and np.all(kp.scales > 0) and np.all(kp.levels >= 1)
    np.testing.assert_array_equal(kp.positions, v[kp.indices])
    with pytest.raises(PrlearnError, match="one value per vertex"):
        detect(v, m.faces, "cotangent", signal=np.ones(3))


def test_harris3d_finds_the_eight_corners_of_a_cube(cube):
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    for normals, tolerance in (("mesh", 1e-6), ("pca", 0.04)):
        kp = harris3d(*cube, radius=0.15, threshold=1e-6, normals=normals)
        assert len(kp) == 8, normals
        distance = np.linalg.norm(kp.positions[:, None] - corners[None], axis=2)
        assert np.all(distance.min(axis=1) < tolerance) and np.all(distance.min(axis=0) < tolerance), normals
        assert np.all(kp.scales == 0.15)


def test_harris3d_default_radius_follows_the_object_not_its_units(cube):
    """The same cube in metres and in millimetres: the same eight corners, scales in each file's unit."""
    metres = harris3d(*cube)
    millimetres = harris3d(cube[0] * 1000.0, cube[1])
    assert len(metres) == 8
    np.testing.assert_array_equal(metres.indices, millimetres.indices)
    np.testing.assert_allclose(millimetres.scales, 1000.0 * metres.scales)


def test_harris3d_radius_far_too_large_is_refused_before_the_neighbourhoods_are_built(cube, caplog):
    import prlearn.keypoints.harris as harris

    fine = trimesh.creation.icosphere(subdivisions=6)  # 40,962 vertices
    with pytest.raises(PrlearnError, match=r"^radius: 3 gives about 40962 neighbours per vertex .* too large"):
        harris.harris3d(fine.vertices, fine.faces, radius=3.0)
    with caplog.at_level("WARNING", logger="prlearn.keypoints.harris"):
        assert len(harris3d(*cube, radius=1e-3)) == 0
    assert "harris3d: no keypoint: radius 0.001 is" in caplog.text


def test_sipiran_bustos_top_eight_are_the_corners(cube):
    kp = harris3d_mesh(*cube, rings=2, fraction=8 / len(cube[0]))
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    distance = np.linalg.norm(kp.positions[:, None] - corners[None], axis=2)
    assert len(kp) == 8 and np.all(distance.min(axis=0) < 0.06)


def test_repeatability_on_hand_made_sets():
    model = Keypoints(np.arange(3), np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([0.2, 0.2, 0.2]),
                      np.ones(3))
    scene = Keypoints(np.arange(3), np.array([[0, 0, 0], [1.05, 0, 0], [0, 3, 0.0]]), np.array([0.2, 0.1, 0.2]),
                      np.ones(3))
    r = repeatability(model, scene)  # l_d = s / 2 = 0.1: the first two repeat
    assert (r.absolute, r.relative) == (2, pytest.approx(2 / 3))
    assert r.scale == pytest.approx((1.0 + ball_overlap_ratio(0.05, 0.2, 0.1)) / 2)
    assert repeatability(model, scene, "edges", mean_edge=0.01).absolute == 1  # l_d = 0.02
    assert ball_overlap_ratio(0.0, 0.2, 0.1) == pytest.approx(1 / 8)  # nested: (r2 / r1)^3
    assert ball_overlap_ratio(0.5, 0.2, 0.1) == 0.0
    assert repeatability(model, Keypoints(np.zeros(0, int), np.zeros((0, 3)), np.zeros(0), np.zeros(0))).relative == 0


@pytest.mark.parametrize("suffix", [".csv", ".ply"])
def test_keypoint_files_round_trip(tmp_path, suffix):
    kp = Keypoints(np.array([3, 7]), np.array([[0.1, 0.2, 0.3], [1, 2, 3.0]]), np.array([0.5, 0.25]),
                   np.array([1e-6, -2.0]), np.array([2, 4]))
    back = Keypoints.load(kp.save(tmp_path / f"k{suffix}"))
    for name in ("indices", "positions", "scales", "responses", "levels"):
        np.testing.assert_allclose(getattr(back, name), getattr(kp, name))
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    with pytest.raises(PrlearnError, match="header"):
        Keypoints.load(tmp_path / "bad.csv")
