"""The public shape models of ``../shared/meshes`` through one catalog YAML: each loads at its real size and renders.

Development data, not part of the package: the module skips where the folder is absent (a user's clone).
"""

from pathlib import Path

import numpy as np
import pytest

from prlearn.catalog import load_catalog
from prlearn.catalog.user_mesh import span
from prlearn.geometry.camera import PinholeCamera
from prlearn.render.dataset import make_renderer
from prlearn.render.variant import use_variant
from prlearn.render.views import ViewBatch

CATALOG = Path(__file__).resolve().parents[1] / "data" / "real_meshes.yaml"
MESHES = CATALOG.parent / "../../../shared/meshes"
pytestmark = pytest.mark.skipif(not MESHES.is_dir(), reason="../shared/meshes is not on this machine")

#: Spans (m) the README's sizes imply: radar models at their published lengths, prints at their entries' scale.
SPANS_M = {"bennu": (560, 590), "itokawa": (535, 560), "castalia": (1600, 1650), "kw4alpha": (1500, 1560),
           "cassini": (17, 20), "dawn": (19.6, 19.8), "voyager": (20, 22), "juno": (19.9, 20.1),
           "messenger": (5.9, 6.1), "rosetta": (31.9, 32.1)}


@pytest.fixture(scope="module")
def real():
    return {o.name: o for o in load_catalog(CATALOG)}


def test_every_model_loads_at_its_real_size(real):
    assert set(real) == set(SPANS_M)
    for name, (low, high) in SPANS_M.items():
        obj = real[name]
        assert low <= span(obj.mesh.vertices) <= high, name
        assert obj.two_sided == (obj.kind == "satellite"), name  # radar models are closed, prints are soups


def test_every_model_renders_lit_at_a_30_degree_phase(real, variant, fast_spp):
    camera = PinholeCamera(width=32, height=32)
    use_variant(variant)
    sun = np.array([[np.sin(np.radians(30.0)), 0.0, -np.cos(np.radians(30.0))]])
    for name, obj in real.items():
        distance = float(camera.range_for_extent(obj.bounding_radius_m, 24.0))
        views = ViewBatch(np.eye(3)[None], np.array([[0.0, 0.0, distance]]), sun, np.array([7], dtype=np.uint64))
        image = make_renderer(obj, camera, fast_spp, variant)(views)
        lit = (image.radiance[0] > 0).sum()
        assert lit >= 0.5 * (image.coverage[0] > 0.5).sum() > 0, name  # not black: normals face the camera
