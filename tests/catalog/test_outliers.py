"""The random outlier-exposure objects: valid, reproducible, varied, and none of the catalog or held-out objects."""

import numpy as np
import pytest

from prlearn.catalog import BUILTIN_NAMES, NOVEL_NAMES, load_catalog
from prlearn.catalog.descriptor import d2_descriptor, l1_distances
from prlearn.catalog.outliers import MIN_DISTANCE, OUTLIER_NAMES, outlier_names


@pytest.fixture(scope="module")
def outliers():
    return load_catalog("outliers")


def test_outliers_are_neither_catalog_nor_held_out_objects(outliers):
    names = [o.name for o in outliers]
    assert names == list(OUTLIER_NAMES) and [o.label for o in outliers] == list(range(len(names)))
    assert not set(names) & (set(BUILTIN_NAMES) | set(NOVEL_NAMES))
    assert {o.kind for o in outliers} == {"satellite", "asteroid"}


def test_outlier_meshes_are_valid_and_centred(outliers):
    for o in outliers:
        m = o.mesh
        assert np.isfinite(m.vertices).all() and len(m.faces) > 0, o.name
        assert set(np.unique(o.face_material)) == set(range(len(o.material_names))), o.name
        if o.kind == "asteroid":
            assert m.is_watertight and m.volume > 0, o.name
            np.testing.assert_allclose(m.center_mass, 0.0, atol=1e-6 * o.bounding_radius_m)


def test_an_outlier_is_the_same_object_every_time(outliers):
    again = load_catalog("outliers")
    for a, b in zip(outliers, again):
        np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    assert outlier_names(2, 1) == ("outlier_satellite_00", "outlier_satellite_01", "outlier_asteroid_00")


def test_outliers_differ_in_shape_from_each_other_and_from_every_known_object(outliers):
    sample = outliers[:: max(1, len(outliers) // 16)]
    a = np.array([d2_descriptor(o.mesh, 0) for o in sample])
    b = np.array([d2_descriptor(o.mesh, 1) for o in sample])
    resampling = np.abs(a - b).sum(1).max()
    assert (l1_distances(a, a) + np.eye(len(a)) * 1e9).min() > 2 * resampling
    known = np.array([d2_descriptor(o.mesh, 1) for o in load_catalog() + load_catalog("novel")])
    assert l1_distances(b, known).min() > MIN_DISTANCE - resampling  # kept away, also under another sampling
    assert MIN_DISTANCE > 2 * resampling
