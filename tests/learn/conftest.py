"""Fixtures of the learning tests."""

import pytest

from prlearn.render import render_dataset


@pytest.fixture
def dataset(tiny_spec):
    """The path of a rendered tiny dataset (the ``tiny_spec`` defaults: 2 objects, 2 bins, 24 x 24 images)."""
    spec = tiny_spec()
    render_dataset(spec, progress=False)
    return spec.path
