"""User meshes through a catalog YAML: units and sizes, formats, soups, orientation, centring, materials per part."""

import logging

import numpy as np
import pytest
import trimesh

from prlearn.catalog import load_catalog
from prlearn.catalog.user_mesh import parse_length, span
from prlearn.errors import PrlearnError


def _catalog(tmp_path, *entries: str) -> list:
    path = tmp_path / "catalog.yaml"
    path.write_text("include_builtin: false\nobjects:\n" + "".join(f"  - {e}\n" for e in entries))
    return load_catalog(path)


def _ellipsoid_km(tmp_path, name="rock.obj") -> trimesh.Trimesh:
    """A 0.5 x 0.3 x 0.2 km ellipsoid with its origin at a corner of its box, as radar models are not."""
    mesh = trimesh.creation.icosphere(subdivisions=3)
    mesh.apply_scale([0.25, 0.15, 0.1])
    mesh.apply_translation([0.25, 0.15, 0.1])
    mesh.export(tmp_path / name)
    return mesh


def test_units_scale_the_file_and_the_origin_moves_to_the_centre_of_mass(tmp_path):
    _ellipsoid_km(tmp_path)
    rock = _catalog(tmp_path, "{name: rock, kind: asteroid, mesh: rock.obj, units: km}")[0]
    np.testing.assert_allclose(rock.mesh.extents, [500.0, 300.0, 200.0], rtol=1e-3)
    np.testing.assert_allclose(rock.mesh.center_mass, 0.0, atol=1e-6)
    assert not rock.two_sided and rock.material_names == ("regolith",)


@pytest.mark.parametrize("size, expected_span", [("span_m: 520", 520.0), ("span_m: '0.52 km'", 520.0),
                                                 ("span_m: 566.5 m", 566.5), ("units: km", 500.0), ("units: cm", 0.005),
                                                 ("units: 170 m", 85.0)])
def test_a_size_is_a_number_or_a_string_with_a_unit(tmp_path, size, expected_span):
    _ellipsoid_km(tmp_path)
    rock = _catalog(tmp_path, f"{{name: rock, kind: asteroid, mesh: rock.obj, {size}}}")[0]
    np.testing.assert_allclose(span(rock.mesh.vertices), expected_span, rtol=1e-6)


def test_volume_equivalent_diameter(tmp_path):
    _ellipsoid_km(tmp_path)
    rock = _catalog(tmp_path, "{name: rock, kind: asteroid, mesh: rock.obj, diameter_m: 492}")[0]
    np.testing.assert_allclose(np.cbrt(6 * rock.mesh.volume / np.pi), 492.0, rtol=1e-9)


def test_a_km_model_without_units_is_loaded_as_metres_with_a_warning(tmp_path, caplog):
    _ellipsoid_km(tmp_path, "warn.obj")
    with caplog.at_level(logging.INFO, logger="prlearn.catalog.user_mesh"):
        rock = _catalog(tmp_path, "{name: rock, kind: asteroid, mesh: warn.obj}")[0]
    np.testing.assert_allclose(rock.mesh.extents.max(), 0.5, rtol=1e-3)
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1 and "objects[0] (rock)" in warnings[0] and "implausible for a asteroid" not in warnings[0]
    assert "0.5 m is implausible for an asteroid" in warnings[0]
    summary = [r.getMessage() for r in caplog.records if r.levelno == logging.INFO]
    assert "642 vertices" in summary[0] and "file taken as metres" in summary[0]


@pytest.mark.parametrize("entry, message", [
    ("size_m: 566.5", r"objects\[0\] \(rock\)\.size_m: ambiguous.*span_m"),
    ("units: miles", r"objects\[0\] \(rock\)\.units: must be one of \['m', 'km', 'cm', 'mm'\] or the length"),
    ("units: 3", r"objects\[0\] \(rock\)\.units: must be one of"),
    ("span_m: 566.5 furlongs", r"objects\[0\] \(rock\)\.span_m: a length is a number"),
    ("span_m: -3", r"objects\[0\] \(rock\)\.span_m: must be a positive length"),
    ("span_m: 1.2.3 m", r"objects\[0\] \(rock\)\.span_m: '1.2.3' is not a number"),
    ("units: km, span_m: 500", r"objects\[0\] \(rock\): give at most one of"),
    ("material: gold", r"objects\[0\] \(rock\)\.material: unknown 'gold'; known: \['mli_foil'"),
    ("material: {panel: solar_cell}", r"objects\[0\] \(rock\)\.material: no part\(s\) \['panel'\] in the mesh"),
    ("colour: red", r"objects\[0\]: unknown keys \['colour'\]"),
])
def test_bad_entries_are_one_line_errors_naming_the_entry(tmp_path, entry, message):
    _ellipsoid_km(tmp_path)
    with pytest.raises(PrlearnError, match=message) as info:
        _catalog(tmp_path, f"{{name: rock, kind: asteroid, mesh: rock.obj, {entry}}}")
    assert "\n" not in str(info.value)


def test_parse_length():
    assert parse_length(3, "x") == 3.0 and parse_length(" 2.5km ", "x") == 2500.0 and parse_length("40 mm", "x") == 0.04
    with pytest.raises(PrlearnError, match="x: must be a positive length"):
        parse_length(True, "x")


def test_a_pds_tab_shape_model_is_read_as_obj(tmp_path):
    mesh = trimesh.creation.icosphere(subdivisions=2)
    (tmp_path / "model.tab").write_text("".join(f"v {x} {y} {z}\n" for x, y, z in mesh.vertices)
                                        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in mesh.faces))
    rock = _catalog(tmp_path, "{name: rock, kind: asteroid, mesh: model.tab, units: km}")[0]
    assert len(rock.mesh.faces) == len(mesh.faces) and not rock.two_sided
    np.testing.assert_allclose(rock.bounding_radius_m, 1000.0, rtol=1e-6)


def test_an_stl_triangle_soup_is_merged_into_a_closed_surface(tmp_path):
    box = trimesh.creation.box(extents=[300, 100, 100])  # millimetres
    soup = trimesh.Trimesh(box.triangles.reshape(-1, 3), np.arange(3 * len(box.faces)).reshape(-1, 3), process=False)
    soup.export(tmp_path / "cubesat.stl")
    cubesat = _catalog(tmp_path, "{name: cubesat, kind: satellite, mesh: cubesat.stl, units: mm}")[0]
    assert len(cubesat.mesh.vertices) == 8 and cubesat.mesh.is_watertight and not cubesat.two_sided
    np.testing.assert_allclose(cubesat.mesh.extents, [0.3, 0.1, 0.1])


def test_an_inward_facing_closed_mesh_is_turned_outward_and_reported(tmp_path, caplog):
    mesh = _ellipsoid_km(tmp_path, "inverted.obj")
    mesh.invert()
    mesh.export(tmp_path / "inverted.obj")
    with caplog.at_level(logging.INFO, logger="prlearn.catalog.user_mesh"):
        rock = _catalog(tmp_path, "{name: rock, kind: asteroid, mesh: inverted.obj, units: km}")[0]
    assert rock.mesh.volume > 0 and not rock.two_sided
    np.testing.assert_allclose(rock.mesh.face_normals, trimesh.Trimesh(rock.mesh.vertices, rock.mesh.faces).face_normals)
    outward = (np.einsum("ij,ij->i", rock.mesh.face_normals, rock.mesh.triangles_center) > 0).mean()
    assert outward == 1.0
    assert f"{len(mesh.faces)} inward-facing faces turned outward" in caplog.text


def test_an_open_panel_is_rendered_two_sided(tmp_path, caplog):
    panel = trimesh.Trimesh([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    panel.export(tmp_path / "panel.stl")
    with caplog.at_level(logging.INFO, logger="prlearn.catalog.user_mesh"):
        obj = _catalog(tmp_path, "{name: panel, kind: satellite, mesh: panel.stl}")[0]
    assert obj.two_sided and "open surface (4 boundary edges): rendered two-sided" in caplog.text
    np.testing.assert_allclose(obj.mesh.vertices.mean(0), 0.0, atol=1e-12)  # area centroid of an open surface
    with pytest.raises(PrlearnError, match=r"diameter_m: needs a closed mesh"):
        _catalog(tmp_path, "{name: panel, kind: satellite, mesh: panel.stl, diameter_m: 2}")


def _two_group_obj(path) -> None:
    """A box body (group ``bus``) and a thin box panel beside it (group ``array``), as OBJ text."""
    lines, offset = [], 0
    for group, box in (("bus", trimesh.creation.box([1, 1, 1])),
                       ("array", trimesh.creation.box([3, 1, 0.05], trimesh.transformations.translation_matrix([2.5, 0, 0])))):
        lines += [f"v {x} {y} {z}" for x, y, z in box.vertices] + [f"g {group}"]
        lines += [f"f {a + offset + 1} {b + offset + 1} {c + offset + 1}" for a, b, c in box.faces]
        offset += len(box.vertices)
    path.write_text("\n".join(lines) + "\n")


def test_materials_per_obj_group(tmp_path):
    _two_group_obj(tmp_path / "sat.obj")
    sat = _catalog(tmp_path, "{name: sat, kind: satellite, mesh: sat.obj, material: {array: solar_cell, default: mli_foil}}")[0]
    assert set(sat.material_names) == {"mli_foil", "solar_cell"} and len(sat.mesh.faces) == 24
    parts = sat.submeshes()
    np.testing.assert_allclose(parts["solar_cell"].extents, [3, 1, 0.05])
    np.testing.assert_allclose(parts["mli_foil"].extents, [1, 1, 1])


def test_materials_per_part_file(tmp_path):
    trimesh.creation.box([1, 1, 1]).export(tmp_path / "bus.stl")
    array = trimesh.creation.box([3, 1, 0.05])
    array.apply_translation([2.5, 0, 0])
    array.invert()  # one part inside out: turned outward without mixing up which faces are which material
    array.export(tmp_path / "array.stl")
    sat = _catalog(tmp_path, "{name: sat, kind: satellite, material: metal, "
                             "parts: [{mesh: bus.stl}, {mesh: array.stl, material: solar_cell}]}")[0]
    assert sat.material_names == ("metal", "solar_cell") and not sat.two_sided
    parts = sat.submeshes()
    np.testing.assert_allclose(parts["solar_cell"].extents, [3, 1, 0.05])
    assert parts["solar_cell"].volume > 0 and parts["metal"].volume > 0
    with pytest.raises(PrlearnError, match=r"objects\[0\] \(sat\)\.parts\[1\]\.material: unknown 'cells'"):
        _catalog(tmp_path, "{name: sat, kind: satellite, parts: [{mesh: bus.stl}, {mesh: array.stl, material: cells}]}")
    with pytest.raises(PrlearnError, match=r"objects\[0\] \(sat\): give either mesh"):
        _catalog(tmp_path, "{name: sat, kind: satellite, mesh: bus.stl, parts: [{mesh: bus.stl}]}")


def test_span_is_the_diameter_of_the_point_set():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(500, 3))
    brute = np.sqrt(((points[:, None] - points[None]) ** 2).sum(-1).max())
    assert span(points) == pytest.approx(brute)


def test_regions_paint_a_single_part_file_by_place(tmp_path, caplog):
    """One STL (no parts): the faces beyond the bus become solar cells, those in a box on top a dish."""
    bus = trimesh.creation.box([1, 1, 1])
    arrays = [trimesh.creation.box([3, 1, 0.05], trimesh.transformations.translation_matrix([s * 2.5, 0, 0]))
              for s in (1, -1)]
    antenna = trimesh.creation.box([0.4, 0.4, 0.1], trimesh.transformations.translation_matrix([0, 0, 0.55]))
    trimesh.util.concatenate([bus, *arrays, antenna]).export(tmp_path / "print.stl")
    with caplog.at_level(logging.INFO, logger="prlearn.catalog.user_mesh"):
        sat = _catalog(tmp_path, "{name: sat, kind: satellite, mesh: print.stl, material: mli_foil, regions: "
                                 "[{material: solar_cell, beyond_m: 1.0}, {material: dish, box_m: [[-1, -1, 0.5], [1, 1, 1]]}]}")[0]
    parts = sat.submeshes()
    assert set(sat.material_names) == {"mli_foil", "solar_cell", "dish"}
    np.testing.assert_allclose(parts["solar_cell"].bounds[:, 0], [-4.0, 4.0])
    # the antenna's top and sides (its bottom lies on the bus, below the box once centred on the centre of mass)
    assert len(parts["dish"].faces) == 10 and parts["dish"].triangles_center[:, 2].min() >= 0.5
    assert "regions: solar_cell on 24 faces, dish on 10 faces" in caplog.text
    with caplog.at_level(logging.WARNING, logger="prlearn.catalog.user_mesh"):
        _catalog(tmp_path, "{name: sat2, kind: satellite, mesh: print.stl, regions: [{material: dish, beyond_m: 50}]}")
    assert "objects[0] (sat2).regions[0]: selects no face" in caplog.text
    for bad, message in (("[{material: dish}]", r"regions\[0\]: must be a mapping with material and one of"),
                         ("[{material: gold, beyond_m: 1}]", r"regions\[0\]\.material: unknown 'gold'"),
                         ("[{material: dish, box_m: [[1, 1, 1], [0, 0, 0]]}]", r"regions\[0\]\.box_m: must be"),
                         ("{material: dish}", r"regions: must be a non-empty list")):
        with pytest.raises(PrlearnError, match=message):
            _catalog(tmp_path, f"{{name: sat3, kind: satellite, mesh: print.stl, regions: {bad}}}")
