"""Ray-cast primitive offsets against closed forms, and the offset tables' interpolation."""

import numpy as np
import pytest

from prlearn.coi import (
    Box,
    Cylinder,
    Ellipsoid,
    OffsetTable,
    centroid_offset,
    ellipsoid_uniform_offset,
    primitive_offset,
)
from prlearn.coi.primitives import cast
from prlearn.errors import PrlearnError
from prlearn.geometry import random_rotations

PHASES = np.radians([0.0, 25.0, 70.0, 115.0, 150.0])


@pytest.mark.parametrize("law", ["uniform", "lambert", "lommel_seeliger"])
def test_unit_ellipsoid_is_the_sphere_closed_form(law):
    offsets = primitive_offset(Ellipsoid((1.0, 1.0, 1.0)), np.eye(3), PHASES, law, resolution=768)
    np.testing.assert_allclose(offsets[:, 0], centroid_offset(PHASES, law), atol=5e-4)
    np.testing.assert_allclose(offsets[:, 1], 0.0, atol=1e-9)


def test_tilted_ellipsoid_matches_the_affine_closed_form():
    for r in random_rotations(np.random.default_rng(1), 3):
        cast_offsets = primitive_offset(Ellipsoid((1.0, 0.6, 0.35)), r, PHASES, "uniform", resolution=512)
        np.testing.assert_allclose(cast_offsets, ellipsoid_uniform_offset((1.0, 0.6, 0.35), r, PHASES), atol=1e-3)
        np.testing.assert_allclose(cast_offsets[:, 1], 0.0, atol=1e-3)  # uniform: always on the sun line


def test_tilted_lambert_ellipsoid_leaves_the_sun_line():
    r = random_rotations(np.random.default_rng(1), 1)[0]
    assert np.max(np.abs(primitive_offset(Ellipsoid((1.0, 0.6, 0.35)), r, PHASES, "lambert")[:, 1])) > 0.01


@pytest.mark.parametrize("shape, area", [(Box((1.0, 0.6, 0.4)), 4 * 1.0 * 0.6), (Cylinder(0.5, 1.0), np.pi * 0.25)])
def test_cast_silhouette_areas(shape, area):
    samples = cast(shape, np.eye(3), resolution=1024)
    assert len(samples.xy) * samples.cell_area == pytest.approx(area, rel=4e-3)
    np.testing.assert_allclose(samples.normals[:, 2], -1.0)  # the face toward the camera


def test_side_on_cylinder_silhouette_is_a_rectangle():
    side_on = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])  # axis along image y
    samples = cast(Cylinder(0.5, 1.0), side_on, resolution=512)
    assert len(samples.xy) * samples.cell_area == pytest.approx(2.0, rel=5e-3)


def test_table_reproduces_tabulated_attitudes_and_uses_symmetry(tmp_path):
    phases = np.radians(np.arange(0.0, 161.0, 20.0))
    table = OffsetTable.build(Box(), "lambert", phases, n_attitudes=64, resolution=64)
    r = random_rotations(np.random.default_rng(0), 1)[0]  # the table's first attitude (same seed)
    direct = primitive_offset(Box(), r, np.radians(40.0), "lambert", resolution=64)[0]
    np.testing.assert_allclose(table.lookup(np.radians(40.0), r, k=1), direct, atol=1e-12)
    half_turn_z = np.diag([-1.0, -1.0, 1.0])  # a symmetry of the box: same image, same offset
    np.testing.assert_allclose(table.lookup(np.radians(40.0), r @ half_turn_z, k=1), direct, atol=1e-12)
    loaded = OffsetTable.load(table.save(tmp_path / "box.npz"))
    np.testing.assert_array_equal(loaded.offsets, table.offsets)


def test_table_lookup_in_image_rotates_with_the_sun():
    phases = np.radians(np.arange(0.0, 161.0, 20.0))
    table = OffsetTable.build(Ellipsoid((1.0, 1.0, 1.0)), "lambert", phases, n_attitudes=8, resolution=128)
    offset = table.lookup_in_image(np.radians(60.0), np.eye(3), sun_uv=[0.0, -2.0])
    assert offset[0] == pytest.approx(0.0, abs=1e-9)
    assert offset[1] == pytest.approx(-centroid_offset(np.radians(60.0), "lambert"), abs=3e-3)


def test_table_errors(tmp_path):
    table = OffsetTable.build(Box(), "lambert", np.radians([0.0, 60.0]), n_attitudes=4, resolution=32)
    with pytest.raises(PrlearnError, match="outside the table"):
        table.lookup(np.radians(90.0), np.eye(3))
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a table")
    with pytest.raises(PrlearnError, match="not a COI offset table"):
        OffsetTable.load(bad)
