"""Closed-form sphere offsets against a pixel grid, independent quadrature and high-precision arithmetic."""

import mpmath
import numpy as np
import pytest
from scipy import integrate

from prlearn.coi import LAWS, centroid_offset, lunar_lambert, sphere_moments
from prlearn.errors import PrlearnError

GRID_PHASES_DEG = np.r_[np.arange(0.0, 176.0, 5.0), 177.0, 178.0]


def pixel_grid_offset(phase_rad: float, law: str, n: int = 600, sub: int = 24) -> float:
    """Offset from an n x n pixel grid over [-1, 1]^2 (upper half: the image is symmetric in y).

    Pixels are sampled at their centre, except those within a pixel of the limb (r = 1) or
    of the projected terminator (the ellipse x^2 + cos^2 g y^2 = cos^2 g), which are
    supersampled sub x sub: a fine grid where the integrand jumps.
    """
    h = 2.0 / n
    c = -1 + h * (np.arange(n) + 0.5)
    x, y = (a.ravel() for a in np.meshgrid(c, c[c > 0]))
    k = np.cos(phase_rad) ** 2
    ellipse = np.abs(x * x + k * y * y - k) / np.maximum(2 * np.hypot(x, k * y), 1e-12)
    edge = (np.abs(np.hypot(x, y) - 1) < h) | (ellipse < h)
    s = h * ((np.arange(sub) + 0.5) / sub - 0.5)
    sx, sy = (a.ravel() for a in np.meshgrid(s, s))
    px = np.concatenate([x[~edge], (x[edge, None] + sx).ravel()])
    py = np.concatenate([y[~edge], (y[edge, None] + sy).ravel()])
    area = np.concatenate([np.full((~edge).sum(), h * h), np.full(edge.sum() * sub * sub, (h / sub) ** 2)])
    inside = px * px + py * py < 1
    z = np.sqrt(np.maximum(1 - px * px - py * py, 0.0))
    mu0 = px * np.sin(phase_rad) + z * np.cos(phase_rad)
    radiance = {"uniform": np.ones_like(z), "lambert": mu0, "lommel_seeliger": mu0 / np.maximum(mu0 + z, 1e-300)}[law]
    weight = np.where(inside & (mu0 > 0), radiance, 0.0) * area
    return float(weight @ px / weight.sum())


@pytest.mark.parametrize("law", LAWS)
def test_closed_form_matches_a_fine_pixel_grid_to_1e_3_radius(law):
    phases = np.radians(GRID_PHASES_DEG)
    closed = centroid_offset(phases, law)
    grid = np.array([pixel_grid_offset(g, law) for g in phases])
    assert np.max(np.abs(closed - grid)) < 1e-3


def _lune_offset(g: float, law: str) -> float:
    """The offset by adaptive 2D quadrature over the lit, visible lune (not the closed-form algebra)."""
    def radiance(t, p):
        mu, mu0 = np.sin(t) * np.sin(p), np.sin(t) * np.sin(p + g)
        return {"uniform": 1.0, "lambert": mu0, "lommel_seeliger": mu0 / (mu0 + mu) if mu0 + mu > 0 else 0.5}[law]
    opts = {"epsabs": 0, "epsrel": 1e-11}
    flux = integrate.dblquad(lambda t, p: radiance(t, p) * np.sin(t) ** 2 * np.sin(p), 0, np.pi - g, 0, np.pi, **opts)
    moment = integrate.dblquad(lambda t, p: radiance(t, p) * np.sin(t) ** 3 * np.sin(p) * np.cos(p),
                               0, np.pi - g, 0, np.pi, **opts)
    return moment[0] / flux[0]


@pytest.mark.parametrize("law", LAWS)
def test_closed_form_matches_lune_quadrature_up_to_the_crescent(law):
    for phase_deg in (10.0, 100.0, 176.0, 179.0, 179.9):
        g = np.radians(phase_deg)
        assert centroid_offset(g, law) == pytest.approx(_lune_offset(g, law), rel=1e-7, abs=1e-9)


def _mp_offset(phase_rad: float, law: str) -> float:
    """The closed forms evaluated naively with 50 digits: the reference for the series branches."""
    mpmath.mp.dps = 50
    g = mpmath.mpf(phase_rad)
    lam = mpmath.sin(g) + (mpmath.pi - g) * mpmath.cos(g)
    if law == "uniform":
        return float(4 * (1 - mpmath.cos(g)) / (3 * mpmath.pi))
    if law == "lambert":
        return float(3 * mpmath.pi / 16 * mpmath.sin(g) * (1 + mpmath.cos(g)) / lam)
    ls = 1 - mpmath.sin(g / 2) * mpmath.tan(g / 2) * mpmath.log(mpmath.cot(g / 4))
    return float(2 / (3 * mpmath.pi) * mpmath.tan(g / 2) * lam / ls)


@pytest.mark.parametrize("law", LAWS)
def test_stable_near_both_ends_and_across_the_series_switch(law):
    phases = np.radians([1e-9, 1e-4, 0.5, 140.0, 145.1, 145.2, 151.3, 151.5, 170.0, 179.0, 179.9, 179.999, 179.99999])
    ours = centroid_offset(phases, law)
    reference = np.array([_mp_offset(g, law) for g in phases])
    assert np.all(np.isfinite(ours))
    np.testing.assert_allclose(ours, reference, rtol=2e-9, atol=1e-15)


def test_known_values_and_limits():
    assert centroid_offset(0.0, "lambert") == 0.0 and centroid_offset(0.0, "lommel_seeliger") == 0.0
    assert centroid_offset(np.pi / 2, "uniform") == pytest.approx(4 / (3 * np.pi))
    assert centroid_offset(np.pi / 2, "lambert") == pytest.approx(3 * np.pi / 16)
    near_180 = np.pi - 1e-7
    assert centroid_offset(near_180, "lambert") == pytest.approx(9 * np.pi / 32, rel=1e-9)
    assert centroid_offset(near_180, "lommel_seeliger") == pytest.approx(8 / (3 * np.pi), rel=1e-9)
    # Disk-integrated phase functions: Lambert sphere (sin g + (pi - g) cos g) / pi, normalised at g = 0.
    g = np.radians(70.0)
    flux, _ = sphere_moments(np.array([0.0, g]), "lambert")
    assert flux[1] / flux[0] == pytest.approx((np.sin(g) + (np.pi - g) * np.cos(g)) / np.pi)


def test_mixed_laws_mix_moments_not_offsets():
    g = np.radians([20.0, 80.0, 130.0])
    law = lunar_lambert(0.4)
    (f_ls, m_ls), (f_l, m_l) = sphere_moments(g, "lommel_seeliger"), sphere_moments(g, "lambert")
    expected = (0.8 * m_ls + 0.6 * m_l) / (0.8 * f_ls + 0.6 * f_l)
    np.testing.assert_allclose(centroid_offset(g, law), expected)
    naive = 0.4 * centroid_offset(g, "lommel_seeliger") + 0.6 * centroid_offset(g, "lambert")
    assert np.max(np.abs(centroid_offset(g, law) - naive)) > 1e-4
    assert centroid_offset(g, {"lambert": 3.0}) == pytest.approx(centroid_offset(g, "lambert"))


@pytest.mark.parametrize("bad, match", [(np.pi, "180"), (-0.1, "180"), (np.nan, "finite"), ([0.1, 4.0], "229")])
def test_bad_phase_is_a_one_line_error(bad, match):
    with pytest.raises(PrlearnError, match=match):
        centroid_offset(bad, "lambert")


@pytest.mark.parametrize("law, match", [("hapke", "unknown 'hapke'"), ({"lambert": -1.0}, "weights"),
                                        ({"lambert": 0.0}, "weights")])
def test_bad_law_is_a_one_line_error(law, match):
    with pytest.raises(PrlearnError, match=match):
        centroid_offset(0.5, law)
