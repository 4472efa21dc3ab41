"""Shape from silhouette: ideal silhouettes of a sphere and an ellipsoid, rendered ones, and bad views."""

import os

import numpy as np
import pytest
import trimesh

from prlearn.errors import PrlearnError
from prlearn.geometry import PinholeCamera, random_rotations
from prlearn.shape import EmptyHull, Views, chamfer_fraction, consistent, sphere_carving, volumetric_iou, voxel_hull


def ideal_views(semi_axes, n: int = 30, size: int = 160, seed: int = 0) -> Views:
    """Exact silhouettes of an ellipsoid: a pixel is inside when its ray meets the ellipsoid (pinhole camera)."""
    camera = PinholeCamera(width=size, height=size, focal_length_m=0.1, pixel_pitch_m=10e-6)
    distance = float(camera.range_for_extent(max(semi_axes), 0.8 * size))
    v, u = np.mgrid[:size, :size]
    rays = camera.pixel_rays(u.ravel().astype(float), v.ravel().astype(float))
    rotations = random_rotations(np.random.default_rng(seed), n)
    t = np.array([0.0, 0.0, distance])
    a = np.asarray(semi_axes, dtype=float)
    masks = []
    for r in rotations:
        o, d = (-r.T @ t) / a, (rays @ r) / a  # object frame, scaled to the unit sphere
        qa, qb, qc = np.sum(d * d, 1), d @ o, o @ o - 1.0
        masks.append((qb * qb - qa * qc > 0).reshape(size, size))
    return Views(np.array(masks), rotations, np.tile(t, (n, 1)), camera)


def ellipsoid_mesh(semi_axes) -> trimesh.Trimesh:
    m = trimesh.creation.icosphere(subdivisions=5)
    m.apply_scale(semi_axes)
    return m


@pytest.fixture(scope="module", params=[(1.0, 1.0, 1.0), (1.0, 0.7, 0.5)], ids=["sphere", "ellipsoid"])
def case(request):
    return request.param, ideal_views(request.param)


def test_sphere_carving_recovers_the_shape_from_30_ideal_silhouettes(case):
    axes, views = case
    carved = sphere_carving(views, max_radius=1.3)
    assert carved.is_watertight
    assert volumetric_iou(carved, ellipsoid_mesh(axes), resolution=128) >= 0.97
    assert chamfer_fraction(carved, ellipsoid_mesh(axes)) < 0.01


def test_voxel_hull_agrees(case):
    axes, views = case
    occupancy, surface = voxel_hull(views, max_radius=1.3, resolution=64)
    assert volumetric_iou(surface, ellipsoid_mesh(axes), resolution=96) >= 0.95
    cell = (2 * 1.3 / 64) ** 3
    assert occupancy.sum() * cell == pytest.approx(4 / 3 * np.pi * np.prod(axes), rel=0.1)


def test_fewer_views_carve_less():
    axes = (1.0, 0.7, 0.5)
    truth = ellipsoid_mesh(axes)
    one = volumetric_iou(sphere_carving(ideal_views(axes, n=1), 1.3), truth, resolution=64)
    many = volumetric_iou(sphere_carving(ideal_views(axes, n=14), 1.3), truth, resolution=64)
    assert one < 0.8 < many


def test_a_point_beyond_the_frame_is_outside_the_silhouette():
    camera = PinholeCamera(width=16, height=16, focal_length_m=0.1, pixel_pitch_m=10e-6)
    full = Views(np.ones((1, 16, 16), dtype=bool), np.eye(3)[None], np.array([[0.0, 0.0, 5.0]]), camera)
    pitch = 5.0 * 10e-6 / 0.1  # object-frame length of one pixel at the range
    beyond = np.array([[(16.5 - camera.cx) * pitch, 0.0, 0.0], [(-1.5 - camera.cx) * pitch, 0.0, 0.0]])
    inside = np.array([[(15.0 - camera.cx) * pitch, 0.0, 0.0]])  # on the last column's centre
    assert not consistent(beyond, full).any()  # reads the zero padding, not the edge column
    assert consistent(inside, full).all()


def test_rendered_carving_gains_from_more_views():
    from prlearn.catalog import load_catalog
    from prlearn.shape.silhouettes import silhouette_views

    obj = next(o for o in load_catalog() if o.name == "eros")
    views = silhouette_views(obj, 50, extent_px=16.0, seed=0, spp=16, variant=os.environ.get("PRLEARN_TEST_VARIANT", "auto"))
    iou = {n: volumetric_iou(sphere_carving(Views(views.masks[:n], views.r_cam_obj[:n], views.t_cam[:n], views.camera),
                                            1.25 * obj.bounding_radius_m, subdivisions=3, radial_steps=96),
                             obj.mesh, resolution=64) for n in (14, 50)}
    assert iou[50] >= iou[14] > 0.8, iou  # a binary mask at 1/2 loses accuracy here (0.75 -> 0.64)


def test_bad_views_are_one_line_errors():
    camera = PinholeCamera(width=16, height=16)
    good = np.zeros((2, 16, 16), dtype=bool)
    good[:, 6:10, 6:10] = True
    r, t = np.tile(np.eye(3), (2, 1, 1)), np.tile([0.0, 0.0, 5.0], (2, 1))
    with pytest.raises(PrlearnError, match="empty"):
        Views(np.zeros((2, 16, 16), dtype=bool), r, t, camera)
    with pytest.raises(PrlearnError, match="one pose"):
        Views(good, r[:1], t, camera)
    with pytest.raises(PrlearnError, match="rotation matrices"):
        Views(good, 2 * r, t, camera)
    with pytest.raises(PrlearnError, match="in front"):
        Views(good, r, -t, camera)
    opposite = good.copy()
    opposite[1] = False
    opposite[1, 0:2, 0:2] = True  # the two silhouettes share no point
    shifted = np.stack([np.eye(3), np.eye(3)])
    with pytest.raises(EmptyHull, match="no voxel centre lies inside every silhouette"):
        voxel_hull(Views(opposite, shifted, t, camera), max_radius=1.0, resolution=16)


def test_sfs_script_writes_results_and_figure(tmp_path):
    import csv
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    variant = os.environ.get("PRLEARN_TEST_VARIANT")
    args = ["sfs.objects=[bennu,fuse]", "sfs.views=[1,4]", "sfs.extent_px=[16]", "sfs.spp=4", "sfs.iou_resolution=40",
            "sfs.radial_steps=48", "sfs.sphere_subdivisions=3", "sfs.voxel_resolution=32", "progress=false",
            f"hydra.run.dir={tmp_path}/run", *([f"sfs.variant={variant}"] if variant else [])]
    result = subprocess.run([sys.executable, str(root / "scripts" / "sfs.py"), *args], capture_output=True, text=True,
                            cwd=tmp_path, env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    rows = list(csv.DictReader((tmp_path / "run" / "results.csv").open()))
    assert len(rows) == 2 * 2 * 2 and set(rows[0]) >= {"object", "kind", "method", "views", "extent_px", "iou", "chamfer"}
    bennu = {(r["method"], r["views"]): float(r["iou"]) for r in rows if r["object"] == "bennu"}
    assert bennu[("sphere", "4")] > bennu[("sphere", "1")]
    assert (tmp_path / "run" / "iou_vs_views.png").stat().st_size > 1000
    bad = subprocess.run([sys.executable, str(root / "scripts" / "sfs.py"), "sfs.objects=[tardis]",
                          f"hydra.run.dir={tmp_path}/bad"], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert bad.returncode == 2 and "tardis" in bad.stderr.strip().splitlines()[-1]


def test_an_object_too_thin_to_carve_is_a_failed_reconstruction_not_a_stopped_study():
    """Voyager at 16 px is a 1 px bus and a 2 px dish on a 13 m boom: no point is inside all 30 silhouettes;
    at 32 px a few voxels of the bus are. Neither stops a study: the first is no answer, the second what it gives."""
    from prlearn.catalog import load_catalog, select_objects
    from prlearn.keypoints.graphs import GraphCatalog, graph_from_mesh
    from prlearn.shape.identify import ShapeCatalog
    from prlearn.shape.recognition import _identify_carved
    from prlearn.shape.silhouettes import silhouette_views
    from prlearn.shape.study import SfsConfig, run_sfs

    variant = os.environ.get("PRLEARN_TEST_VARIANT", "auto")
    config = SfsConfig(objects=("voyager",), methods=("voxel",), views=(30,), extent_px=(16.0,), spp=4,
                       voxel_resolution=32, iou_resolution=32, variant=variant)
    (row,) = run_sfs(config, progress=False)
    assert row["iou"] == 0.0 and np.isnan(row["chamfer"])
    voyager, eros, dawn = select_objects(load_catalog(), ["voyager", "eros", "dawn"], "objects")
    views = silhouette_views(voyager, 30, 16.0, 0, 4, variant)
    radius = 1.25 * voyager.bounding_radius_m
    with pytest.raises(EmptyHull):
        voxel_hull(views, radius, 32)
    index = GraphCatalog([graph_from_mesh("eros", eros.mesh.vertices, eros.mesh.faces)])
    shapes = ShapeCatalog(["eros", "dawn"], [eros.mesh, dawn.mesh])
    graph_answer, shape_answer = _identify_carved(views, "voxel", radius, index, shapes)
    assert graph_answer.name is None and shape_answer.name is None and np.isnan(shape_answer.distance)
    bus_only = silhouette_views(voyager, 30, 32.0, 0, 4, variant)
    assert 0 < voxel_hull(bus_only, radius, 64)[0].sum() < 100
    graph_answer, shape_answer = _identify_carved(bus_only, "voxel", radius, index, shapes)
    assert graph_answer.name is None and shape_answer.name is None and shape_answer.distance > shapes.max_distance
