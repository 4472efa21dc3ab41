"""Mitsuba renders of analytic spheres agree with the closed forms (the issue's 2 % criterion)."""

import numpy as np
import pytest

from prlearn.coi import centroid_offset
from prlearn.coi.validation import render_sphere_offsets

PHASES_DEG = (30.0, 60.0, 90.0, 120.0)


@pytest.fixture(scope="module", params=["lambert", "lommel_seeliger"])
def check(request, variant):
    spp = 64 if not variant.startswith("scalar") else 16
    return render_sphere_offsets(request.param, PHASES_DEG, size_px=160, spp=spp, variant=variant)


def test_rendered_sphere_offsets_within_2_percent(check):
    assert np.max(np.abs(check.relative_error)) < 0.02


def test_the_check_tells_the_laws_apart(check):
    other = "lommel_seeliger" if check.law == "lambert" else "lambert"
    wrong = centroid_offset(np.radians(check.phase_deg), other)
    assert np.abs((check.rendered[0] - wrong[0]) / wrong[0]) > 0.05  # at 30 deg the laws differ by ~8 %
