"""Shape variants: seeded, centred, stretched within their bounds, the object's faces and materials kept, and
nearest in shape to their own object; appendages widened within bounds or stowed, the body kept."""

import dataclasses

import numpy as np
import pytest

from prlearn.catalog import load_catalog, select_objects
from prlearn.catalog.descriptor import d2_descriptor, l1_distances
from prlearn.catalog.objects import CatalogObject
from prlearn.catalog.parts import assemble, box, cylinder
from prlearn.catalog.variants import appendages, class_variants, principal_axes, shape_variant, vary_appendages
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


@pytest.fixture(scope="module")
def boomed():
    """A 1 m box with a 6 m boom and a 0.9 m strut, both 0.1 m across (metres, object frame)."""
    mesh, face_material, names = assemble([box((1.0, 1.0, 1.0), (0, 0, 0), "mli_foil"),
                                           cylinder(0.05, (0.5, 0, 0), (6.5, 0, 0), "metal"),
                                           cylinder(0.05, (0, 0.5, 0), (0, 1.4, 0), "white_paint")])
    return CatalogObject("boomed", "satellite", 0, mesh, face_material, names)


def test_appendages_are_the_thin_long_parts(boomed, objects):
    found = sorted(appendages(boomed.mesh), key=lambda a: a.length_m)
    assert [round(a.length_m, 2) for a in found] == [0.9, 6.0]
    assert all(a.width_m == pytest.approx(0.1, rel=0.05) for a in found)
    assert abs(found[1].axis[0]) == pytest.approx(1.0)
    assert appendages(objects["itokawa"].mesh) == []  # an asteroid is one thick part


def test_varied_appendages_are_widened_within_bounds_and_the_body_is_kept(boomed):
    body = boomed.face_material == boomed.material_names.index("mli_foil")
    for seed in range(5):
        varied = vary_appendages(boomed, 4.0, 0.0, np.random.default_rng(seed))
        assert np.array_equal(varied.mesh.faces, boomed.mesh.faces)
        assert np.allclose(varied.mesh.vertices[np.unique(boomed.mesh.faces[body])],
                           boomed.mesh.vertices[np.unique(boomed.mesh.faces[body])])
        for part in appendages(boomed.mesh):
            length, width = _extents(varied.mesh.vertices[part.vertices], part.axis)
            assert length == pytest.approx(part.length_m)
            assert 1.0 - 1e-9 <= width / part.width_m <= 4.0 + 1e-9
    boom = max(appendages(boomed.mesh), key=lambda a: a.length_m)
    widths = [_extents(vary_appendages(boomed, 4.0, 0.0, np.random.default_rng(s)).mesh.vertices[boom.vertices],
                       boom.axis)[1] for s in range(5)]
    assert len(set(np.round(widths, 6))) == 5  # each draw its own


def _extents(points: np.ndarray, axis: np.ndarray) -> tuple[float, float]:
    """Length along ``axis`` and largest width across it of ``points`` [N, 3]."""
    along = points @ axis
    across = points - np.outer(along, axis)
    return float(np.ptp(along)), 2.0 * float(np.linalg.norm(across - across.mean(axis=0), axis=1).max())


def test_only_long_appendages_are_stowed_and_materials_follow_the_faces(boomed):
    stowed = vary_appendages(boomed, 1.0, 0.999999, np.random.default_rng(0))
    def faces_of(obj, material):
        return int((obj.face_material == obj.material_names.index(material)).sum())

    assert faces_of(stowed, "metal") == 0  # the 6 m boom is left out ...
    for kept in ("white_paint", "mli_foil"):  # ... the 0.9 m strut (shorter than 0.2 diameters) and the body stay
        assert faces_of(stowed, kept) == faces_of(boomed, kept)
    assert len(stowed.face_material) == len(stowed.mesh.faces) < len(boomed.mesh.faces)
    assert stowed.bounding_radius_m < 2.0 < boomed.bounding_radius_m


def test_a_variant_with_appendage_settings_is_seeded_and_differs_from_one_without(objects):
    hubble = objects["hubble"]
    plain = shape_variant(hubble, 1, 0.15, 0.04)
    varied = shape_variant(hubble, 1, 0.15, 0.04, appendage_width=4.0)
    again = shape_variant(hubble, 1, 0.15, 0.04, appendage_width=4.0)
    assert np.array_equal(varied.mesh.vertices, again.mesh.vertices)
    assert not np.allclose(varied.mesh.vertices, plain.mesh.vertices)


def test_every_variant_with_varied_appendages_stays_its_own_class():
    catalog = sorted(load_catalog(None), key=lambda o: o.label)
    variants = class_variants(catalog, 3, 0.0, 0.0, appendage_width=4.0, appendage_stowed=0.3)
    reference = np.stack([d2_descriptor(o.mesh) for o in catalog])
    for own, obj in enumerate(catalog):
        for v in variants[obj.name][1:]:
            assert l1_distances(d2_descriptor(v.mesh)[None], reference)[0].argmin() == own
    cassini = [len(appendages(v.mesh)) for v in variants["cassini"]]
    assert cassini[0] == 4 and all(n <= 4 for n in cassini)
