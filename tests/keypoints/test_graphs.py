"""Keypoint-graph recognition: every catalog object from its own keypoints under rigid motion, and no false confidence."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from prlearn.catalog import BUILTIN_NAMES, NOVEL_NAMES
from prlearn.errors import PrlearnError
from prlearn.geometry import random_rotations
from prlearn.keypoints.graphs import GraphCatalog, KeypointGraph, MatchConfig, graph_from_mesh, graph_size, kabsch
from prlearn.keypoints.study import RepeatabilityConfig, study_meshes


@pytest.fixture(scope="module")
def catalog():
    meshes = study_meshes(RepeatabilityConfig(meshes=tuple(BUILTIN_NAMES), max_edge_fraction=0.06))
    graphs = [graph_from_mesh(m.name, m.vertices, m.faces) for m in meshes]
    return graphs, GraphCatalog(graphs, MatchConfig())


def moved(graph: KeypointGraph, rng, drop=0.2, spurious=5, noise=0.005):
    """Rigid motion, 20 % dropped, 5 spurious points inside the object's extent, noise as a fraction of its size."""
    size = graph_size(graph)
    r, t = random_rotations(rng, 1)[0], rng.normal(size=3) * 5 * size
    keep = rng.random(len(graph.positions)) > drop
    p = graph.positions[keep] @ r.T + t + rng.normal(0, noise * size, (keep.sum(), 3))
    extra = t + rng.uniform(-1.5 * size, 1.5 * size, (spurious, 3))
    scales = rng.uniform(graph.scales.min(), graph.scales.max(), spurious)
    return KeypointGraph("measured", np.vstack([p, extra]), np.concatenate([graph.scales[keep], scales])), keep, r, t


def test_every_catalog_object_is_identified_from_its_own_keypoints_under_rigid_motion(catalog):
    """20 % of the keypoints dropped, 5 spurious points, 0.5 % noise; the pose is checked up to the keypoints' own
    symmetry (a symmetric spacecraft matches itself in more than one pose, all of them right)."""
    _, index = catalog
    rng = np.random.default_rng(0)
    precision, residuals = [], []
    for graph, size in zip(index.graphs, index.sizes):
        measured, keep, r, t = moved(graph, rng)
        result = index.match(measured)
        if len(graph.positions) < 10:  # after the drop, fewer than the 6 consistent pairs a match needs
            assert result.name in (None, graph.name), (graph.name, result.name)
            continue
        assert result.name == graph.name, (graph.name, result.name, result.score)
        assert result.score > 0.5
        measured_of = {c: m for m, c in enumerate(np.flatnonzero(keep))}  # catalog index -> measured index
        precision.append(np.mean([measured_of.get(c) == m for m, c in result.pairs]))
        found = graph.positions @ result.rotation.T + result.translation  # the catalog set placed by the found pose
        truth = graph.positions @ r.T + t
        residuals.append(np.median(cKDTree(truth).query(found)[0]) / size)
    assert len(precision) >= 11 and np.median(precision) > 0.9, np.round(precision, 2)
    assert max(residuals) < 0.03, np.round(residuals, 3)


def test_graphs_match_across_an_independent_triangulation(catalog):
    """Another triangulation of the surface (MeshLab isotropic remeshing) at half the density, moved rigidly."""
    from prlearn.mesh import surface_radius
    from prlearn.mesh.remesh import hausdorff_distance, isotropic_remesh

    _, index = catalog
    names = ("galileo", "bennu", "itokawa")
    meshes = {m.name: m for m in study_meshes(RepeatabilityConfig(meshes=names, max_edge_fraction=0.06))}
    rng = np.random.default_rng(2)
    # A spacecraft of sharp-edged parts, a rough asteroid and a smooth elongated one, whose radial extrema are at the
    # scale of the whole body (a ladder topped at half the radius found none: 3 keypoints in all, too few to match).
    # Cassini's and Voyager's graphs, their buses coarse beside 11-13 m booms, do not survive re-meshing (docs/shape.md).
    for name, mesh in meshes.items():
        v, f = isotropic_remesh(mesh.vertices, mesh.faces, resolution=0.5)
        assert len(v) < 0.6 * len(mesh.vertices)
        assert hausdorff_distance((mesh.vertices, mesh.faces), (v, f)) < 0.05 * surface_radius(mesh.vertices, mesh.faces)
        result = index.match(graph_from_mesh("x", v @ random_rotations(rng, 1)[0].T + 10.0, f))
        assert result.name == name, (name, result.name, result.score)


def test_a_graph_that_cannot_match_is_skipped_by_name(caplog):
    rng = np.random.default_rng(4)
    good = KeypointGraph("good", rng.normal(size=(12, 3)), np.ones(12))
    with caplog.at_level("WARNING"):
        index = GraphCatalog([good, KeypointGraph("smooth", np.zeros((2, 3)), np.ones(2)),
                              KeypointGraph("point", np.zeros((4, 3)), np.ones(4))])
    assert [g.name for g in index.graphs] == ["good"] and set(index.skipped) == {"smooth", "point"}
    assert "'smooth'" in caplog.text and "2 keypoints" in caplog.text
    with pytest.raises(PrlearnError, match="no usable keypoint graph"):
        GraphCatalog([KeypointGraph("smooth", np.zeros((2, 3)), np.ones(2))])


def test_radial_signal_is_the_normalised_distance_from_the_surface_centroid():
    import trimesh

    from prlearn.keypoints.graphs import graph_signal

    box = trimesh.creation.box(extents=(2.0, 1.0, 0.5))
    v, f = trimesh.remesh.subdivide_to_size(box.vertices, box.faces, 0.2)
    signal = graph_signal(v + [5.0, 0, 0], f, "radial")  # translation-invariant: about the surface's own centroid
    np.testing.assert_allclose(signal, np.linalg.norm(v, axis=1) / np.linalg.norm(v, axis=1).max(), atol=1e-9)
    assert graph_signal(v, f, "mean_curvature") is None
    with pytest.raises(PrlearnError, match="signal"):
        graph_signal(v, f, "colour")


def test_fewer_than_three_points_and_random_points_are_no_match(catalog):
    _, index = catalog
    two = KeypointGraph("two", np.zeros((2, 3)), np.ones(2))
    assert index.match(two).name is None
    rng = np.random.default_rng(3)
    for graph in catalog[0][::4]:  # random points of each object's size and scale range
        size = graph_size(graph)
        noise = KeypointGraph("noise", rng.uniform(-1.5 * size, 1.5 * size, (25, 3)),
                              rng.uniform(graph.scales.min(), graph.scales.max(), 25))
        assert index.match(noise).name is None


def test_a_large_graph_is_recognised_from_a_bare_majority_of_its_keypoints(catalog):
    """55 % of FUSE's 38 keypoints found and as many spurious ones: a score of 0.55, far above any other graph's
    (another triangulation of a boxy spacecraft keeps about that share; docs/shape.md)."""
    graphs, index = catalog
    fuse = next(g for g in graphs if g.name == "fuse")
    rng = np.random.default_rng(6)
    keep = rng.permutation(len(fuse.positions))[: round(0.55 * len(fuse.positions))]
    size = graph_size(fuse)
    spurious = len(fuse.positions) - len(keep)
    measured = KeypointGraph("measured", np.vstack([fuse.positions[keep], rng.uniform(-1.5 * size, 1.5 * size, (spurious, 3))]),
                             np.concatenate([fuse.scales[keep], rng.uniform(fuse.scales.min(), fuse.scales.max(), spurious)]))
    result = index.match(measured)
    assert result.name == "fuse" and 0.5 <= result.score < 0.65, (result.name, result.score)
    assert result.runner_up < result.score / 1.5


def test_a_measurement_two_catalog_graphs_explain_equally_is_no_match(catalog):
    """Lowe's ratio test: a twin of Bennu's graph in the catalog makes Bennu's own keypoints ambiguous."""
    graphs, _ = catalog
    bennu = next(g for g in graphs if g.name == "bennu")
    rng = np.random.default_rng(7)
    twin = KeypointGraph("twin", bennu.positions + rng.normal(0, 0.002 * graph_size(bennu), bennu.positions.shape),
                         bennu.scales)
    measured, *_ = moved(bennu, rng)
    assert GraphCatalog(graphs, MatchConfig()).match(measured).name == "bennu"
    ambiguous = GraphCatalog([*graphs, twin], MatchConfig()).match(measured)
    assert ambiguous.name is None and ambiguous.runner_up > 0.8 * ambiguous.score > 0.5, ambiguous


def test_graph_catalog_files_round_trip(tmp_path, catalog):
    from prlearn.keypoints.graphs import load_graphs, save_graphs

    graphs, _ = catalog
    back = load_graphs(save_graphs(tmp_path / "graphs.npz", graphs))
    assert [g.name for g in back] == [g.name for g in graphs]
    np.testing.assert_array_equal(back[3].positions, graphs[3].positions)
    (tmp_path / "bad.npz").write_bytes(b"nope")
    with pytest.raises(PrlearnError, match="not a keypoint-graph catalog"):
        load_graphs(tmp_path / "bad.npz")


def test_kabsch_recovers_a_proper_rotation():
    rng = np.random.default_rng(5)
    src = rng.normal(size=(6, 3))
    r = random_rotations(rng, 1)[0]
    fitted_r, fitted_t = kabsch(src, src @ r.T + [1.0, 2.0, 3.0])
    np.testing.assert_allclose(fitted_r, r, atol=1e-10)
    np.testing.assert_allclose(fitted_t, [1.0, 2.0, 3.0], atol=1e-10)


def test_recognition_script_writes_results_and_summary(tmp_path):
    import csv
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    variant = os.environ.get("PRLEARN_TEST_VARIANT")
    args = ["graph_recognition.objects=[bennu,fuse]", "graph_recognition.trials=1", "graph_recognition.vertex_levels=[0.01]",
            "graph_recognition.sfs_extents_px=[16]", "graph_recognition.sfs_views=4", "graph_recognition.sfs_methods=[voxel]",
            "progress=false", f"hydra.run.dir={tmp_path}/run", *([f"graph_recognition.variant={variant}"] if variant else [])]
    result = subprocess.run([sys.executable, str(root / "scripts" / "graph_recognition.py"), *args], capture_output=True,
                            text=True, cwd=tmp_path, env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    rows = list(csv.DictReader((tmp_path / "run" / "results.csv").open()))
    assert {r["case"] for r in rows} == {"rigid", "vertex_noise", "remeshed", "sfs_voxel", "sfs_voxel_d2", "novel"}
    novel = [r for r in rows if r["case"] == "novel"]  # 8 held-out objects, as built and re-meshed: in no catalog
    assert len(novel) == 16 and {r["object"] for r in novel} == set(NOVEL_NAMES)
    assert all(r["predicted"] == "" and r["recognised"] == "True" and r["wrong"] == "False" for r in novel), novel
    assert all(r["candidate"] in ("", "bennu", "fuse") and 0 <= float(r["runner_up"]) <= 1 for r in novel)
    assert len(rows) == 2 * 6 + 16
    d2 = [r for r in rows if r["case"] == "sfs_voxel_d2"]  # the same carving, identified by its D2 distribution
    assert all(float(r["d2_distance"]) >= 0 and r["wrong"] == str(r["predicted"] not in ("", r["object"])) for r in d2)
    remeshed = [r for r in rows if r["case"] == "remeshed"]  # another triangulation of the same surface
    assert {float(r["level"]) for r in remeshed} == {1.0, 0.5}
    assert all(int(r["vertices"]) > 0 and float(r["hausdorff"]) < 0.05 for r in remeshed), remeshed
    rigid = [r for r in rows if r["case"] == "rigid"]
    assert all(r["recognised"] == "True" for r in rigid)  # a two-object catalog, own keypoints
    from prlearn.keypoints.graphs import load_graphs

    assert [g.name for g in load_graphs(tmp_path / "run" / "graphs.npz")] == ["bennu", "fuse"]
    summary = list(csv.DictReader((tmp_path / "run" / "summary.csv").open()))
    assert {"case", "level", "recognised", "wrong", "cnn_accuracy"} <= set(summary[0])
