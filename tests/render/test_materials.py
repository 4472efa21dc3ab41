"""Every material name a catalog entry may use renders as a Mitsuba BSDF, and no other name does."""

import os

import mitsuba as mi
import pytest

from prlearn.catalog.materials import MATERIAL_NAMES
from prlearn.errors import PrlearnError
from prlearn.render.materials import MATERIALS, bsdf_dict
from prlearn.render.variant import use_variant


def test_catalog_material_names_and_rendered_bsdfs_are_one_set():
    assert set(MATERIALS) == set(MATERIAL_NAMES)
    use_variant(os.environ.get("PRLEARN_TEST_VARIANT", "auto"))
    for name in MATERIAL_NAMES:
        assert isinstance(mi.load_dict(bsdf_dict(name)), mi.BSDF), name
    with pytest.raises(PrlearnError, match="unknown 'gold'"):
        bsdf_dict("gold")
