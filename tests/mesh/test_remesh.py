"""Independent triangulations: another mesh of the same surface at the asked density, and a clear error without
pymeshlab."""

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

import prlearn.mesh.remesh as remesh
from prlearn.errors import PrlearnError
from prlearn.mesh import mean_edge_length, surface_radius


@pytest.mark.parametrize("resolution", [1.0, 0.5])
def test_isotropic_remesh_is_another_triangulation_of_the_same_surface(resolution):
    box = trimesh.creation.box(extents=(2.0, 1.0, 0.4))  # sharp edges and corners, as on a spacecraft bus
    v, f = trimesh.remesh.subdivide_to_size(box.vertices, box.faces, 0.1)
    new_v, new_f = remesh.isotropic_remesh(v, f, resolution)
    assert 0.5 * resolution < len(new_v) / len(v) < 1.6 * resolution, (len(v), len(new_v))
    nearest, _ = cKDTree(v).query(new_v)
    assert np.median(nearest) > 0.1 * mean_edge_length(v, f)  # the vertices are new ones, not the old ones
    distance = remesh.hausdorff_distance((v, f), (new_v, new_f))
    assert distance < 0.01 * surface_radius(v, f)  # the same surface, corners kept
    assert np.abs(new_v).max(axis=0) == pytest.approx([1.0, 0.5, 0.2], abs=1e-6)


def test_remeshing_without_pymeshlab_is_a_one_line_error(monkeypatch):
    monkeypatch.setattr(remesh, "remeshing_available", lambda: False)
    box = trimesh.creation.box()
    with pytest.raises(PrlearnError, match=r"pymeshlab: pip install -e '\.\[meshlab\]'"):
        remesh.isotropic_remesh(box.vertices, box.faces)
    with pytest.raises(PrlearnError, match="resolution"):
        remesh.isotropic_remesh(box.vertices, box.faces, resolution=0.0)
