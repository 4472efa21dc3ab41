"""The exact finite-range sphere offset: orthographic limit, O(R/d) error, and a brute-force ray-cast check."""

import numpy as np
import pytest

from prlearn.coi import LAWS, centroid_offset, orthographic_error, perspective_offset
from prlearn.errors import PrlearnError

PHASES = np.radians([5.0, 30.0, 60.0, 90.0, 120.0, 150.0])


@pytest.mark.parametrize("law", LAWS)
def test_infinite_range_is_the_closed_form(law):
    np.testing.assert_allclose(perspective_offset(PHASES, np.inf, law), centroid_offset(PHASES, law), atol=1e-6)


@pytest.mark.parametrize("law", LAWS)
def test_orthographic_error_shrinks_like_r_over_d(law):
    near, far = orthographic_error(PHASES, 100.0, law), orthographic_error(PHASES, 1000.0, law)
    assert np.max(np.abs(near)) > 1e-3  # at R/d = 0.01 the error is visible ...
    np.testing.assert_allclose(far * 10, near, rtol=0.05, atol=2e-5)  # ... and linear in R/d


def brute_force_offset(phase_rad: float, distance: float, law: str, n: int = 1500) -> float:
    """Pinhole ray cast of a unit sphere at (0, 0, distance) on an n x n grid of normalised image points."""
    r = 1.0 / np.sqrt(distance**2 - 1)
    c = r * (-1 + 2 * (np.arange(n) + 0.5) / n) * 1.001
    u, v = np.meshgrid(c, c)
    d = np.stack([u, v, np.ones_like(u)], -1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    b = d[..., 2] * distance
    disc = b * b - (distance**2 - 1)
    t = b - np.sqrt(np.maximum(disc, 0))
    n_vec = d * t[..., None] - np.array([0, 0, distance])
    sun = np.array([np.sin(phase_rad), 0, -np.cos(phase_rad)])
    mu0, mu = n_vec @ sun, -np.sum(n_vec * d, axis=-1)
    radiance = {"uniform": np.ones_like(mu0), "lambert": mu0, "lommel_seeliger": mu0 / np.maximum(mu0 + mu, 1e-12)}
    w = np.where((disc > 0) & (mu0 > 0), radiance[law], 0.0)
    return float((w * u).sum() / w.sum() / r)


@pytest.mark.parametrize("law", LAWS)
def test_quadrature_matches_a_brute_force_pinhole_ray_cast_at_close_range(law):
    for phase_deg in (40.0, 110.0):
        g = np.radians(phase_deg)
        assert perspective_offset(g, 3.0, law) == pytest.approx(brute_force_offset(g, 3.0, law), abs=2e-3)


def test_fully_dark_geometry_and_bad_range_are_errors():
    with pytest.raises(PrlearnError, match="no lit point is visible"):
        perspective_offset(np.radians(170.0), 3.0, "lambert")
    with pytest.raises(PrlearnError, match="outside the sphere"):
        perspective_offset(0.5, 0.9, "lambert")
