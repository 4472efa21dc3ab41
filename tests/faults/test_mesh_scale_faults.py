"""User meshes at any scale: cleaned at unit size (nothing lost to absolute tolerances), and a mesh that cannot be
rendered (no surface, a span outside single precision) is one line naming the entry."""

from __future__ import annotations

import pytest
import trimesh
import yaml

from prlearn.catalog import load_catalog
from prlearn.errors import PrlearnError


def _sphere_obj(path, scale: float) -> int:
    """An icosphere of radius ``scale`` as OBJ text at full double precision (trimesh's exporter keeps 8 decimals);
    returns its face count."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    lines = [f"v {x * scale:.17g} {y * scale:.17g} {z * scale:.17g}" for x, y, z in sphere.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in sphere.faces]
    path.write_text("\n".join(lines) + "\n")
    return len(sphere.faces)


def _catalog(tmp_path, mesh_file: str, **size) -> str:
    path = tmp_path / "catalog.yaml"
    path.write_text(yaml.safe_dump({"include_builtin": False,
                                    "objects": [{"name": "rock", "kind": "asteroid", "mesh": mesh_file, **size}]}))
    return str(path)


@pytest.mark.parametrize("scale", [1e-8, 1e30])
def test_a_mesh_at_an_extreme_scale_keeps_every_face_once_its_size_is_given(tmp_path, scale):
    faces = _sphere_obj(tmp_path / "rock.obj", scale)
    rock = load_catalog(_catalog(tmp_path, "rock.obj", span_m=5.0))[0]
    assert len(rock.mesh.faces) == faces == 320
    assert rock.mesh.extents.max() == pytest.approx(5.0, rel=1e-3)


@pytest.mark.parametrize("scale", [1e-8, 1e30])
def test_a_span_the_renderer_cannot_hold_is_one_line(tmp_path, scale):
    _sphere_obj(tmp_path / "rock.obj", scale)
    with pytest.raises(PrlearnError, match=r"^objects\[0\] \(rock\): a span of .* m is outside what the renderer holds"):
        load_catalog(_catalog(tmp_path, "rock.obj"))


@pytest.mark.parametrize("text, message", [
    ("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n", "every face of a part has zero area"),
    ("v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n", "every vertex of a part lies at one point"),
])
def test_a_mesh_without_a_surface_is_one_line(tmp_path, text, message):
    (tmp_path / "flat.obj").write_text(text)
    with pytest.raises(PrlearnError, match=rf"^objects\[0\] \(rock\).*{message}"):
        load_catalog(_catalog(tmp_path, "flat.obj", span_m=1.0))
