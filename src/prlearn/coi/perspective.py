r"""Exact COI offset of a sphere at finite range (pinhole camera), by fast quadrature.

At range d from a sphere of radius R the camera sees a cap of half-angle
beta_max = acos(R/d), not a hemisphere, the limb images at the normalised radius
tan(asin(R/d)) = R / sqrt(d² - R²), and the emission angle varies over the disc. The
orthographic closed forms of :mod:`prlearn.coi.sphere` are the limit R/d -> 0.

Frame: camera at the origin looking along +z (OpenCV), sphere centre c = (0, 0, D) with
D = d/R (unit radius), sun s = (sin g, 0, -cos g), so the phase angle at the centre is g
and the sun projects toward +u. A surface point is p = c + n with
n = (sin b cos a, sin b sin a, -cos b), 0 <= b <= beta_max. On it

    mu0 = n·s = sin b cos a sin g + cos b cos g,   mu = (D cos b - 1) / |p|,
    (u, v) = (p_x, p_y) / p_z,   du dv = mu |p| / p_z³ dA,   dA = sin b db da,

(the pinhole Jacobian: solid angle mu dA / |p|², divided by cos³ of the off-axis angle).
For each azimuth a the lit set mu0 > 0 is one interval of b, found in closed form from
mu0 = rho sin(b + phi) with phi = atan2(cos g, cos a sin g); Gauss-Legendre nodes on
that interval and the trapezoidal rule in a (periodic) integrate the flux and the first
moment of u to about 1e-9 of the radius. Brightness is radiance (no cos⁴ vignetting, as
Mitsuba's perspective sensor records it).
"""

from __future__ import annotations

import numpy as np

from prlearn.coi.sphere import Law, centroid_offset, check_phase, law_weights
from prlearn.errors import require


def _radiance(law: dict[str, float], mu0: np.ndarray, mu: np.ndarray) -> np.ndarray:
    out = np.zeros_like(mu0)
    for name, w in law.items():
        if name == "uniform":
            out += w
        elif name == "lambert":
            out += w * mu0
        else:
            out += w * mu0 / np.maximum(mu0 + mu, 1e-300)
    return out


def _lit_interval(g: float, azimuth: np.ndarray, beta_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Per azimuth, the interval [lo, hi] within [0, beta_max] where mu0 > 0 (empty: lo == hi)."""
    phi = np.arctan2(np.cos(g), np.cos(azimuth) * np.sin(g))
    best_lo, best_hi = np.zeros_like(azimuth), np.zeros_like(azimuth)
    for k in (-1, 0, 1):
        lo = np.clip(-phi + 2 * np.pi * k, 0.0, beta_max)
        hi = np.clip(np.pi - phi + 2 * np.pi * k, 0.0, beta_max)
        take = hi - lo > best_hi - best_lo
        best_lo, best_hi = np.where(take, lo, best_lo), np.where(take, hi, best_hi)
    return best_lo, best_hi


def _moments(g: float, distance: float, law: dict[str, float], n_azimuth: int, n_polar: int):
    finite = np.isfinite(distance)
    beta_max = np.arccos(1.0 / distance) if finite else 0.5 * np.pi
    azimuth = (np.arange(n_azimuth) + 0.5) * (2 * np.pi / n_azimuth)
    lo, hi = _lit_interval(g, azimuth, beta_max)
    x, w = np.polynomial.legendre.leggauss(n_polar)
    b = lo[:, None] + (hi - lo)[:, None] * (x[None, :] + 1) / 2
    wb = w[None, :] * (hi - lo)[:, None] / 2
    a = azimuth[:, None]
    mu0 = np.sin(b) * np.cos(a) * np.sin(g) + np.cos(b) * np.cos(g)
    if finite:
        pz = distance - np.cos(b)
        norm_p = np.sqrt(distance**2 - 2 * distance * np.cos(b) + 1)
        mu = (distance * np.cos(b) - 1) / norm_p
        jacobian = mu * norm_p / pz**3
        u = np.sin(b) * np.cos(a) / pz
    else:
        mu = np.cos(b)
        jacobian = mu
        u = np.sin(b) * np.cos(a)
    integrand = _radiance(law, np.maximum(mu0, 0.0), np.maximum(mu, 0.0)) * jacobian * np.sin(b) * wb
    da = 2 * np.pi / n_azimuth
    return float(integrand.sum() * da), float((integrand * u).sum() * da)


def perspective_offset(phase_rad, range_over_radius, law: Law, n_azimuth: int = 2048,
                       n_polar: int = 48) -> np.ndarray:
    """COI offset of a sphere at range d = ``range_over_radius`` x R, in apparent radii, toward the sun.

    The apparent radius is that of the imaged limb, R / sqrt(d² - R²) in normalised image
    units, as :meth:`prlearn.geometry.PinholeCamera.extent_px` uses; ``range_over_radius``
    = inf gives the orthographic value (equal to :func:`prlearn.coi.centroid_offset`).
    Vectorised over broadcast ``phase_rad`` and ``range_over_radius``; the sphere is on the
    boresight (off-axis, the offset changes by a further O((R/d) x field angle)). Beyond
    phase 180 deg - asin(R/d) no lit point is visible: a one-line error.
    """
    weights = law_weights(law)
    g = check_phase(phase_rad)
    dist = np.asarray(range_over_radius, dtype=float)
    require(bool(np.all(dist > 1.0)), "range_over_radius: the camera must be outside the sphere (d/R > 1)")
    g, dist = np.broadcast_arrays(g, dist)
    dark = g >= np.pi - np.arcsin(1.0 / dist)
    if dark.any():
        i = np.flatnonzero(dark.ravel())[0]
        require(False, f"phase_rad: at {np.degrees(g.ravel()[i]):.4g} deg and d/R = {dist.ravel()[i]:.4g} no lit "
                       f"point is visible (needs phase < 180 deg - asin(R/d)); the COI is undefined")
    out = np.empty(g.shape)
    for idx in np.ndindex(g.shape):
        flux, moment = _moments(float(g[idx]), float(dist[idx]), weights, n_azimuth, n_polar)
        radius = 1.0 / np.sqrt(dist[idx] ** 2 - 1.0) if np.isfinite(dist[idx]) else 1.0
        out[idx] = moment / flux / radius
    return out


def orthographic_error(phase_rad, range_over_radius, law: Law) -> np.ndarray:
    """Orthographic closed form minus the exact perspective offset, in apparent radii."""
    return centroid_offset(phase_rad, law) - perspective_offset(phase_rad, range_over_radius, law)
