"""Identity from the D2 shape distribution of a carved hull: the nearest catalog object, or no match."""

import os

import numpy as np
import pytest
import trimesh

from prlearn.catalog import load_catalog
from prlearn.errors import PrlearnError
from prlearn.shape import sphere_carving
from prlearn.shape.identify import ShapeCatalog
from prlearn.shape.silhouettes import silhouette_views


@pytest.fixture(scope="module")
def catalog():
    objects = load_catalog()
    return {o.name: o for o in objects}, ShapeCatalog([o.name for o in objects], [o.mesh for o in objects])


@pytest.mark.parametrize("name", ["bennu", "eros"])
def test_an_asteroid_carved_from_30_silhouettes_at_48_px_is_identified(catalog, name):
    """The chain seed 000 sketches: silhouettes -> visual hull -> identity (the keypoint graphs of these hulls miss)."""
    objects, shapes = catalog
    obj = objects[name]
    views = silhouette_views(obj, 30, 48.0, 1, 4, os.environ.get("PRLEARN_TEST_VARIANT", "auto"))  # seed 1: not tuned on
    match = shapes.identify(sphere_carving(views, 1.25 * obj.bounding_radius_m, subdivisions=3, radial_steps=96))
    assert match.name == name and match.distance <= shapes.max_distance and match.margin > 0


def test_a_shape_the_catalog_does_not_hold_is_no_match(catalog):
    _, shapes = catalog
    plate = trimesh.creation.box([10.0, 10.0, 0.2])  # a flat plate: like no catalog object
    match = shapes.identify(plate)
    assert match.name is None and match.distance > shapes.max_distance


def test_its_own_mesh_is_at_a_small_distance_and_bad_input_is_an_error(catalog):
    objects, shapes = catalog
    finer = trimesh.Trimesh(*trimesh.remesh.subdivide(objects["vesta"].mesh.vertices, objects["vesta"].mesh.faces))
    match = shapes.identify(finer)  # the same surface, other triangles: another sample of its distances
    assert match.name == "vesta" and 0 < match.distance < 0.05
    with pytest.raises(PrlearnError, match="at least two"):
        ShapeCatalog(["x"], [trimesh.creation.icosphere()])
    with pytest.raises(PrlearnError, match="max_distance"):
        ShapeCatalog(["a", "b"], [trimesh.creation.icosphere(), trimesh.creation.box()], max_distance=0.0)
    with pytest.raises(PrlearnError, match="no faces"):
        shapes.identify(trimesh.Trimesh(np.zeros((3, 3)), np.zeros((0, 3), dtype=int)))
