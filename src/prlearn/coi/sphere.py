r"""Closed-form centre-of-intensity (COI) offset of a sphere, orthographic view.

Setting. A sphere of unit radius is seen along the viewing direction v (object toward
camera) under a distant sun in direction s (object toward sun) at phase angle
g = angle(s, v). Image coordinates (x, y) are the orthographic projection, x along the sun
direction projected into the image, so the COI lies on the x axis at

    offset(g) = M(g) / F(g)      (in units of the apparent radius, toward the sun),

with the flux F and first moment M of the image brightness I over the lit, visible part,

    F = ∫∫ I dx dy,    M = ∫∫ x I dx dy.

Radiance laws (per unit albedo, mu0 = cos incidence = n·s, mu = cos emission = n·v):

    uniform          I = 1                    (lit and visible: a flat-shaded silhouette)
    lambert          I = mu0
    lommel_seeliger  I = mu0 / (mu0 + mu)

Derivation. The lit, visible region is a lune between the limb (n·v = 0) and the
terminator (n·s = 0), great circles that meet on the y axis with dihedral angle pi - g.
With n = (sin t cos p, cos t, sin t sin p) (t from the y axis, p from +x toward v = +z),
visibility is 0 < p < pi, illumination -g < p < pi - g, so the lune is 0 < p < pi - g,
0 < t < pi. On it mu = sin t sin p, mu0 = sin t sin(p + g), x = sin t cos p, and the
projected area element is dx dy = mu dA = sin^2 t sin p dt dp. Every law above is
separable in t and p:

    uniform:  F = ∫sin²t dt ∫sin p dp = (pi/2)(1 + cos g)
              M = ∫sin³t dt ∫sin p cos p dp = (2/3) sin² g
    lambert:  F = ∫sin³t dt ∫sin(p+g) sin p dp = (2/3)[sin g + (pi - g) cos g]
              M = ∫sin⁴t dt ∫sin(p+g) sin p cos p dp = (pi/8) sin g (1 + cos g)
    lommel-seeliger (I = sin(p+g) / (sin(p+g) + sin p), independent of t; substitute
    q = p + g/2, so sin(p+g) + sin p = 2 sin q cos(g/2), sin(p+g) sin p = sin²q - sin²(g/2)):
              F = (pi/2)[1 - sin(g/2) tan(g/2) ln cot(g/4)]
              M = (1/3) tan(g/2) [sin g + (pi - g) cos g]

which give

    uniform          offset = 4 (1 - cos g) / (3 pi)
    lambert          offset = (3 pi / 16) sin g (1 + cos g) / [sin g + (pi - g) cos g]
    lommel_seeliger  offset = (2 / (3 pi)) tan(g/2) [sin g + (pi - g) cos g]
                              / [1 - sin(g/2) tan(g/2) ln cot(g/4)]

F reproduces the classical disk-integrated phase functions (Lambert sphere:
(sin g + (pi - g) cos g) / pi; Lommel-Seeliger sphere: 1 - sin(g/2) tan(g/2) ln cot(g/4)),
a check on the setting. Toward g = 180 deg both F and M vanish; the offsets tend to
8/(3 pi) (uniform, Lommel-Seeliger) and 9 pi/32 (Lambert). Near there the brackets
cancel catastrophically and are evaluated by their series in eps = pi - g:
sin g + (pi - g) cos g = sin eps - eps cos eps = sum_k (-1)^(k+1) 2k eps^(2k+1) / (2k+1)!,
and with c = cos(g/2), 1 - sin(g/2) tan(g/2) ln cot(g/4) = 1 - (1 - c²) artanh(c) / c
= sum_k 2 c^(2k) / (4k² - 1).

Mixed laws (for example lunar-Lambert, McEwen 1991: I = 2 L mu0/(mu0+mu) + (1 - L) mu0)
are linear in the radiance, so their offset is sum_i w_i M_i / sum_i w_i F_i: the moments
are mixed, never the offsets. Pass ``law`` as a mapping of law name to weight, or use
:func:`lunar_lambert`. Bias corrections for the sphere go back at least to the optical
navigation literature the seed cites ([24] in seed 000, section 4).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from prlearn.errors import require

LAWS = ("uniform", "lambert", "lommel_seeliger")

#: Law argument: one name, or a mapping of names to non-negative weights of the radiance.
Law = str | Mapping[str, float]


def check_phase(phase_rad, name: str = "phase_rad") -> np.ndarray:
    """Phase angles as a float array; a one-line error unless every value is finite and in [0, pi)."""
    g = np.asarray(phase_rad, dtype=float)
    if not np.all(np.isfinite(g)):
        require(False, f"{name}: phase angle must be finite, got {_first_bad(g, ~np.isfinite(g))}")
    bad = (g < 0) | (g >= np.pi)
    if bad.any():
        require(False, f"{name}: phase angle must be in [0, 180) deg, got {np.degrees(_first_bad(g, bad)):.6g} deg")
    return g


def _first_bad(values: np.ndarray, bad: np.ndarray) -> float:
    return float(values.ravel()[np.flatnonzero(bad.ravel())[0]])


def law_weights(law: Law) -> dict[str, float]:
    """The law as {name: weight}; a one-line error for an unknown name or a bad weight."""
    weights = {law: 1.0} if isinstance(law, str) else {str(k): float(v) for k, v in dict(law).items()}
    unknown = sorted(set(weights) - set(LAWS))
    if unknown:
        require(False, f"law: unknown {unknown[0]!r}; known: {list(LAWS)}")
    require(all(np.isfinite(w) and w >= 0 for w in weights.values()) and sum(weights.values()) > 0,
            f"law: weights must be finite, >= 0 and not all zero, got {weights}")
    return weights


def lunar_lambert(lunar_fraction: float) -> dict[str, float]:
    """McEwen's lunar-Lambert radiance 2 L mu0/(mu0+mu) + (1 - L) mu0 as a law mapping (0 <= L <= 1)."""
    require(0.0 <= lunar_fraction <= 1.0, f"lunar_fraction: must be in [0, 1], got {lunar_fraction}")
    return {"lommel_seeliger": 2.0 * lunar_fraction, "lambert": 1.0 - lunar_fraction}


def _lambert_bracket(g: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """sin g + (pi - g) cos g = sin eps - eps cos eps (eps = pi - g), by its series where eps < 0.5."""
    series = np.zeros_like(g)
    for k in range(1, 9):
        series += (-1) ** (k + 1) * 2 * k * eps ** (2 * k + 1) / math.factorial(2 * k + 1)
    return np.where(eps < 0.5, series, np.sin(g) + eps * np.cos(g))


def _lommel_seeliger_bracket(g: np.ndarray, cos_half: np.ndarray) -> np.ndarray:
    """1 - sin(g/2) tan(g/2) ln cot(g/4): directly, 1 at g = 0, by its series in c = cos(g/2) where c < 0.3."""
    c = cos_half
    series = np.zeros_like(g)
    for k in range(1, 25):
        series += 2 * c ** (2 * k) / (4 * k * k - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        direct = 1.0 + np.sin(g / 2) * np.tan(g / 2) * np.log(np.tan(g / 4))
    return np.where(c < 0.3, series, np.where(g == 0, 1.0, direct))


def _law_moments(g: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    # Every trigonometric term comes from one eps = pi - g near pi, so that flux and moment,
    # both O(eps^3) there, carry the same rounding and their ratio stays exact.
    eps = np.pi - g
    far = g > np.pi / 2
    sin_g = np.where(far, np.sin(eps), np.sin(g))
    cos_half = np.where(far, np.sin(eps / 2), np.cos(g / 2))
    one_plus_cos = 2 * cos_half**2
    if name == "uniform":
        return 0.5 * np.pi * one_plus_cos, (2.0 / 3.0) * sin_g**2
    lam = _lambert_bracket(g, eps)
    if name == "lambert":
        return (2.0 / 3.0) * lam, (np.pi / 8) * sin_g * one_plus_cos
    tan_half = np.where(far, 1.0 / np.tan(np.maximum(eps, 1e-300) / 2), np.tan(g / 2))
    return 0.5 * np.pi * _lommel_seeliger_bracket(g, cos_half), tan_half * lam / 3.0


def sphere_moments(phase_rad, law: Law) -> tuple[np.ndarray, np.ndarray]:
    """Flux F and first moment M of a unit sphere's image (orthographic, per unit albedo).

    Units: F in R² (image area times radiance), M in R³; M points along the sun's
    projected direction. Vectorised over ``phase_rad`` in [0, pi).
    """
    g = check_phase(phase_rad)
    flux, moment = np.zeros_like(g), np.zeros_like(g)
    for name, w in law_weights(law).items():
        f, m = _law_moments(g, name)
        flux, moment = flux + w * f, moment + w * m
    return flux, moment


def centroid_offset(phase_rad, law: Law) -> np.ndarray:
    """COI offset of a sphere from its centre, as a fraction of the apparent radius, toward the sun.

    Orthographic view (range much larger than the radius; see
    :mod:`prlearn.coi.perspective` for the finite-range value). ``law`` is ``"uniform"``,
    ``"lambert"``, ``"lommel_seeliger"`` or a mapping of those names to weights
    (:func:`lunar_lambert`). Closed forms and derivation in this module's docstring.
    """
    flux, moment = sphere_moments(phase_rad, law)
    return moment / flux
