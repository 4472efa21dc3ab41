import numpy as np
import pytest
import trimesh

from prlearn.catalog import BUILTIN_NAMES, load_catalog, select_objects
from prlearn.catalog.descriptor import d2_descriptor
from prlearn.catalog.user_mesh import span
from prlearn.errors import PrlearnError


@pytest.fixture(scope="module")
def catalog():
    return load_catalog()


def test_fourteen_objects_seven_of_each_kind(catalog):
    assert [o.label for o in catalog] == list(range(14))
    assert [o.name for o in catalog] == list(BUILTIN_NAMES)
    assert sum(o.kind == "satellite" for o in catalog) == 7
    assert sum(o.kind == "asteroid" for o in catalog) == 7


def test_meshes_are_valid(catalog):
    for o in catalog:
        m = o.mesh
        assert np.isfinite(m.vertices).all(), o.name
        assert m.area_faces.min() > 1e-9 * m.area, f"{o.name}: degenerate face"
        assert len(o.face_material) == len(m.faces)
        assert set(np.unique(o.face_material)) == set(range(len(o.material_names)))
        if o.kind == "asteroid":
            assert m.is_watertight and m.is_winding_consistent and m.volume > 0, o.name


def test_origin_is_centre_of_mass(catalog):
    for o in catalog:
        if o.kind == "asteroid":
            np.testing.assert_allclose(o.mesh.center_mass, 0.0, atol=1e-6 * o.bounding_radius_m)
        else:  # the assembled mass centre lies well inside the spacecraft's bounding box
            assert (np.abs(o.mesh.bounds).min(axis=0) > 0).all(), o.name


def test_sizes_match_the_cited_dimensions(catalog):
    by = {o.name: o for o in catalog}
    np.testing.assert_allclose(sorted(by["eros"].mesh.extents)[-1], 34400, rtol=0.05)
    np.testing.assert_allclose(sorted(by["vesta"].mesh.extents)[-1], 572600, rtol=0.05)
    np.testing.assert_allclose(sorted(by["itokawa"].mesh.extents)[-1], 535, rtol=0.05)
    np.testing.assert_allclose(sorted(by["dawn"].mesh.extents)[-1], 19.7, rtol=0.05)
    np.testing.assert_allclose(sorted(by["hubble"].mesh.extents)[-1], 16.2, rtol=0.1)


def test_catalog_is_deterministic_across_processes(catalog):
    """Another process builds every object to the same bytes (``load_catalog`` caches within a process, so a second
    call here would compare the cache with itself)."""
    import hashlib
    import subprocess
    import sys

    code = ("import hashlib; from prlearn.catalog import load_catalog; "
            "print(' '.join(hashlib.sha256(o.mesh.vertices.tobytes() + o.mesh.faces.tobytes()).hexdigest()[:16] "
            "for o in load_catalog()))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    here = [hashlib.sha256(o.mesh.vertices.tobytes() + o.mesh.faces.tobytes()).hexdigest()[:16] for o in catalog]
    assert result.stdout.split() == here


def test_objects_are_distinct_in_shape(catalog):
    """Every two objects differ by more than three times the D2 spread of resampling either of them."""
    a = np.array([d2_descriptor(o.mesh, 0) for o in catalog])
    b = np.array([d2_descriptor(o.mesh, 1) for o in catalog])
    resampling = np.abs(a - b).sum(1)
    between = np.abs(a[:, None] - a[None]).sum(-1) + np.eye(len(a)) * 1e9
    assert (between > 3 * np.maximum(resampling[:, None], resampling[None])).all()


def test_submeshes_partition_the_faces(catalog):
    cassini = catalog[0]
    parts = cassini.submeshes()
    assert set(parts) == set(cassini.material_names)
    assert sum(len(m.faces) for m in parts.values()) == len(cassini.mesh.faces)


def _write_yaml(tmp_path, text):
    p = tmp_path / "catalog.yaml"
    p.write_text(text)
    return p


def test_user_catalog_extends_and_replaces(tmp_path):
    trimesh.creation.box(extents=(2, 1, 1)).export(tmp_path / "box.stl")
    trimesh.creation.icosphere(radius=3.0).export(tmp_path / "ball.ply")
    path = _write_yaml(tmp_path, "objects:\n"
                       "  - {name: bennu, kind: asteroid, mesh: ball.ply}\n"
                       "  - {name: cubesat, kind: satellite, mesh: box.stl, material: white_paint, span_m: 0.3}\n")
    cat = load_catalog(path)
    assert len(cat) == 15 and cat[-1].name == "cubesat" and cat[-1].label == 14
    np.testing.assert_allclose(span(cat[-1].mesh.vertices), 0.3)
    bennu = next(o for o in cat if o.name == "bennu")
    np.testing.assert_allclose(bennu.bounding_radius_m, 3.0, rtol=1e-6)
    alone = load_catalog(_write_yaml(tmp_path, "include_builtin: false\nobjects:\n"
                                     "  - {name: cubesat, kind: satellite, mesh: box.stl}\n"))
    assert [o.name for o in alone] == ["cubesat"] and alone[0].label == 0


@pytest.mark.parametrize("entry, message", [
    ("{name: x, kind: asteroid, mesh: missing.obj}", r"objects\[0\] \(x\).mesh: file not found"),
    ("{name: x, kind: comet, mesh: box.stl}", r"objects\[0\] \(x\).kind"),
    ("{name: x, kind: asteroid}", r"objects\[0\].mesh: missing"),
    ("{name: x, kind: asteroid, mesh: empty.obj}", r"objects\[0\] \(x\).mesh: no triangles"),
    ("{name: x, kind: asteroid, mesh: nan.obj}", r"objects\[0\] \(x\).mesh: NaN"),
])
def test_bad_user_entries_name_the_entry_and_path(tmp_path, entry, message):
    trimesh.creation.box().export(tmp_path / "box.stl")
    (tmp_path / "empty.obj").write_text("# nothing\n")
    (tmp_path / "nan.obj").write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    with pytest.raises(PrlearnError, match=message) as info:
        load_catalog(_write_yaml(tmp_path, f"objects:\n  - {entry}\n"))
    assert "\n" not in str(info.value)


def test_missing_catalog_file_and_unknown_object(tmp_path):
    with pytest.raises(PrlearnError, match="catalog.path: file not found"):
        load_catalog(tmp_path / "nope.yaml")
    with pytest.raises(PrlearnError, match=r"unknown object\(s\) \['enterprise'\]"):
        select_objects(load_catalog(), ["bennu", "enterprise"])
