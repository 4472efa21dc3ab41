"""Shape variants: seeded, centred, stretched within their bounds, the object's faces and materials kept, and
nearest in shape to their own object."""

import dataclasses

import numpy as np
import pytest

from prlearn.catalog import load_catalog, select_objects
from prlearn.catalog.descriptor import d2_descriptor, l1_distances
from prlearn.catalog.variants import class_variants, principal_axes, shape_variant
from prlearn.errors import PrlearnError


@pytest.fixture(scope="module")
def objects():
    return {o.name: o for o in select_objects(load_catalog(None), ["itokawa", "hubble"])}


def test_variant_zero_is_the_object_and_the_others_are_seeded_draws(objects):
    obj = objects["itokawa"]
    assert shape_variant(obj, 0, stretch=0.15, warp=0.04) is obj
    first, again = shape_variant(obj, 2, 0.15, 0.04), shape_variant(obj, 2, 0.15, 0.04)
    assert np.array_equal(first.mesh.vertices, again.mesh.vertices)  # the same in every process
    for other in (shape_variant(obj, 1, 0.15, 0.04), shape_variant(obj, 2, 0.15, 0.04, attempt=1),
                  shape_variant(obj, 2, 0.15, 0.04, seed=1)):
        assert not np.allclose(other.mesh.vertices, first.mesh.vertices)


def test_every_variant_is_nearest_in_shape_to_its_own_object():
    catalog = sorted(load_catalog(None), key=lambda o: o.label)
    variants = class_variants(catalog, 3, stretch=0.15, warp=0.04)
    reference = np.stack([d2_descriptor(o.mesh) for o in catalog])
    for own, obj in enumerate(catalog):
        assert variants[obj.name][0] is obj and len(variants[obj.name]) == 3
        for v in variants[obj.name][1:]:
            assert l1_distances(d2_descriptor(v.mesh)[None], reference)[0].argmin() == own


@pytest.mark.parametrize("name", ["itokawa", "hubble"])
def test_a_variant_keeps_faces_materials_and_centre_and_stretches_within_bounds(objects, name):
    obj = objects[name]
    variant = shape_variant(obj, 1, stretch=0.2, warp=0.0)
    assert np.array_equal(variant.mesh.faces, obj.mesh.faces)
    assert np.array_equal(variant.face_material, obj.face_material) and variant.material_names == obj.material_names
    assert (variant.name, variant.label, variant.kind, variant.two_sided) == (obj.name, obj.label, obj.kind, obj.two_sided)
    centre = variant.mesh.center_mass if variant.mesh.is_volume else variant.mesh.vertices.mean(axis=0)
    assert np.linalg.norm(centre) < 0.02 * obj.bounding_radius_m
    q = principal_axes(np.asarray(obj.mesh.vertices))  # without warp: each principal extent scaled by 0.8-1.2
    before = np.ptp(obj.mesh.vertices @ q, axis=0)
    after = np.ptp(variant.mesh.vertices @ q, axis=0)
    assert np.all((after / before > 0.8 - 1e-6) & (after / before < 1.2 + 1e-6))
    assert not np.allclose(after, before)


def test_warp_moves_vertices_by_its_fraction_of_the_bounding_radius(objects):
    obj = objects["itokawa"]
    moved = shape_variant(obj, 1, stretch=0.0, warp=0.05).mesh.vertices - obj.mesh.vertices
    moved -= moved.mean(axis=0)  # the re-centring
    rms = np.sqrt((moved**2).sum(axis=1).mean())
    assert rms == pytest.approx(0.05 * obj.bounding_radius_m, rel=0.1)


def test_bad_variant_settings_are_one_line_errors(objects):
    pair = [objects["itokawa"], objects["hubble"]]
    with pytest.raises(PrlearnError, match="stream.shape_variants: must be >= 1"):
        class_variants(pair, 0, 0.1, 0.0)
    twins = [objects["itokawa"], dataclasses.replace(objects["itokawa"], name="twin", label=1)]
    with pytest.raises(PrlearnError, match="no draw of variant 1 of twin .* lower stream.shape_stretch"):
        class_variants(twins, 2, 0.15, 0.04)  # a twin is as near as the object itself: no draw stays its own
