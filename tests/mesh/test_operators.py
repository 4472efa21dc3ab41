"""Laplace-Beltrami operators: one convention, the sphere's spectrum, libigl parity, curvature, bad meshes."""

import numpy as np
import pytest
import trimesh
from scipy.sparse.linalg import eigsh

from prlearn.catalog import load_catalog
from prlearn.errors import PrlearnError
from prlearn.mesh import KINDS, clean_mesh, gaussian_curvature, laplacian, mean_curvature

SPHERE_SPECTRUM = np.array([0.0, 2, 2, 2, 6, 6, 6, 6, 6])


@pytest.fixture(scope="module")
def icosphere():
    m = trimesh.creation.icosphere(subdivisions=5)  # 10,242 vertices
    return np.asarray(m.vertices), np.asarray(m.faces)


@pytest.mark.parametrize("kind", [k for k in KINDS if k != "mesh_geodesic"])  # on a sphere it is `mesh` (tested below)
def test_unit_sphere_spectrum_within_2_percent(icosphere, kind):
    stiffness, mass = laplacian(*icosphere, kind)
    values = np.sort(eigsh(stiffness, k=9, M=mass, sigma=-1e-3, which="LM")[0])
    assert abs(values[0]) < 1e-6
    np.testing.assert_allclose(values[1:], SPHERE_SPECTRUM[1:], rtol=0.02)


def test_geodesic_mesh_lbo_is_the_mesh_lbo_on_a_smooth_surface(icosphere):
    euclidean, _ = laplacian(*icosphere, "mesh")
    geodesic, _ = laplacian(*icosphere, "mesh_geodesic")
    assert euclidean.nnz == geodesic.nnz  # every pair within the cut-off is found on the surface
    assert abs(euclidean - geodesic).max() < 1e-12 * abs(euclidean).max()


def test_umbrella_l3_split_is_a_property_of_the_icosphere_not_of_resolution():
    """The uniform graph Laplacian is not a consistent discretisation on irregular meshes (Wardetzky et al. 2007):
    on the icosphere its l = 3 eigenvalue (exactly 12) splits 3 + 4 by about -5.5 % / +2.3 %, at every resolution."""
    for subdivisions in (4, 5):
        m = trimesh.creation.icosphere(subdivisions=subdivisions)
        stiffness, mass = laplacian(m.vertices, m.faces, "umbrella")
        l3 = np.sort(eigsh(stiffness, k=16, M=mass, sigma=-1e-2, which="LM")[0])[9:16] / 12 - 1
        assert np.all((l3[:3] > -0.065) & (l3[:3] < -0.045)) and np.all((l3[3:] > 0.015) & (l3[3:] < 0.03)), l3


@pytest.mark.parametrize("kind", KINDS)
def test_convention_symmetric_psd_constant_in_kernel(kind):
    m = trimesh.creation.icosphere(subdivisions=3)
    stiffness, mass = laplacian(m.vertices, m.faces, kind)
    assert abs(stiffness - stiffness.T).max() < 1e-12
    np.testing.assert_allclose(stiffness @ np.ones(len(m.vertices)), 0.0, atol=1e-10)
    assert np.all(mass.diagonal() > 0)
    assert eigsh(stiffness, k=1, which="SA")[0][0] > -1e-9  # positive semi-definite
    assert np.all(stiffness.diagonal() > 0)


def test_cotangent_masses_sum_to_the_area():
    m = trimesh.creation.icosphere(subdivisions=3)
    for mass in ("mixed", "barycentric"):
        assert laplacian(m.vertices, m.faces, "cotangent", mass=mass)[1].diagonal().sum() == pytest.approx(m.area)


def test_cotangent_matches_libigl_on_the_catalog():
    igl = pytest.importorskip("igl")
    for obj in load_catalog():
        v, f, _ = clean_mesh(obj.mesh.vertices, obj.mesh.faces)
        ours = laplacian(v, f, "cotangent")[0]
        theirs = igl.cotmatrix(v, f)
        assert abs(ours + theirs).max() < 1e-10, obj.name


def test_mesh_lbo_h_is_a_length_squared():
    m = trimesh.creation.icosphere(subdivisions=4)
    big = m.copy()
    big.apply_scale(10.0)
    small_l, small_m = laplacian(m.vertices, m.faces, "mesh")
    big_l, big_m = laplacian(big.vertices, big.faces, "mesh")  # default h follows the edge length
    v_small = eigsh(small_l, k=2, M=small_m, sigma=-1e-3, which="LM")[0].max()
    v_big = eigsh(big_l, k=2, M=big_m, sigma=-1e-3, which="LM")[0].max()
    assert v_big == pytest.approx(v_small / 100, rel=1e-6)  # eigenvalues in 1/length^2


def test_mean_and_gaussian_curvature_of_a_sphere():
    m = trimesh.creation.icosphere(subdivisions=4, radius=2.0)
    np.testing.assert_allclose(mean_curvature(m.vertices, m.faces), 0.5, rtol=0.01)
    np.testing.assert_allclose(gaussian_curvature(m.vertices, m.faces), 0.25, rtol=0.02)
    area = laplacian(m.vertices, m.faces, "cotangent")[1].diagonal()
    assert (gaussian_curvature(m.vertices, m.faces) * area).sum() == pytest.approx(4 * np.pi)  # Gauss-Bonnet


def test_clean_mesh_repairs_a_soup_and_reports_it():
    box = trimesh.creation.box()
    soup_v = box.vertices[box.faces].reshape(-1, 3)            # STL-like: every face its own vertices
    soup_f = np.arange(len(soup_v)).reshape(-1, 3)
    extra_v = np.vstack([soup_v, [[5.0, 5.0, 5.0]]])             # an unreferenced vertex
    extra_f = np.vstack([soup_f, [[0, 0, 1]], [[0, 1, 2]]])      # a degenerate and a duplicate face
    v, f, report = clean_mesh(extra_v, extra_f)
    assert (len(v), len(f)) == (8, 12)
    assert report.merged_vertices == 36 - 8 and report.unreferenced_vertices == 1
    assert report.degenerate_faces == 1 and report.duplicate_faces == 1 and report.components == 1
    stiffness, mass = laplacian(v, f, "cotangent")
    assert np.all(np.isfinite(stiffness.data)) and np.all(mass.diagonal() > 0)


def test_non_manifold_edge_and_components_are_counted_and_operators_stay_finite():
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1], [5, 5, 5], [6, 5, 5], [5, 6, 5.0]])
    f = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [5, 6, 7]])  # edge 0-1 has three faces; a second component
    v, f, report = clean_mesh(v, f)
    assert report.non_manifold_edges == 1 and report.components == 2
    for kind in KINDS:
        stiffness, mass = laplacian(v, f, kind)
        assert np.all(np.isfinite(stiffness.data)) and np.all(np.isfinite(mass.diagonal()))


@pytest.mark.parametrize("vertices, faces, match", [
    (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), [[0, 1, 2]], "NaN"),
    (np.eye(3), [[0, 1, 3]], "face indices must be in"),
    (np.eye(3), [[0, 1]], r"faces must be \[F, 3\]"),
    (np.eye(3), np.zeros((0, 3), dtype=int), "no faces"),
    (np.zeros((3, 3)), [[0, 1, 2]], "every face is degenerate"),
])
def test_unrepairable_meshes_are_one_line_errors(vertices, faces, match):
    with pytest.raises(PrlearnError, match=match):
        clean_mesh(vertices, faces)


def test_operators_refuse_uncleaned_meshes_and_unknown_kinds():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 2.0]])
    with pytest.raises(PrlearnError, match="unreferenced"):
        laplacian(v, [[0, 1, 2]], "cotangent")
    with pytest.raises(PrlearnError, match="zero-area"):
        laplacian(v[:3], [[0, 1, 2], [0, 0, 1]], "cotangent")
    with pytest.raises(PrlearnError, match="unknown operator 'fem'"):
        laplacian(v[:3], [[0, 1, 2]], "fem")
