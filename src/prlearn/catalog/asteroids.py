"""The seven built-in asteroids: a base shape plus seeded multi-scale noise and craters (metres).

Every asteroid is a star-shaped surface r(d) over unit directions d (object frame, +z the
spin axis), sampled on a subdivided icosahedron, so each mesh is watertight and
outward-facing by construction. Dimensions (full axes) are the published shape-model
values cited per object.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import trimesh

RadiusFn = Callable[[np.ndarray], np.ndarray]


def ellipsoid_radius(d: np.ndarray, semi_axes, center=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Distance from the origin along unit directions ``d`` [N, 3] to an ellipsoid's far surface.

    Solves |A^-1 (t d - c)| = 1 for the larger root t; 0 where the ray misses it (an
    ellipsoid that does not contain the origin only contributes in its own direction).
    """
    a = np.asarray(semi_axes, dtype=float)
    c = np.asarray(center, dtype=float)
    p, q = d / a, c / a
    qa, qb, qc = (p * p).sum(1), -2.0 * (p @ q), q @ q - 1.0
    disc = qb * qb - 4 * qa * qc
    return np.maximum((-qb + np.sqrt(np.maximum(disc, 0.0))) / (2 * qa), 0.0) * (disc > 0)


def superellipsoid_radius(d: np.ndarray, semi_axes, exponent: float) -> np.ndarray:
    """Radius of |x/a|^p + |y/b|^p + |z/c|^p = 1 along unit directions ``d``; p < 2 gives edges, p = 1 an octahedron."""
    s = (np.abs(d / np.asarray(semi_axes, dtype=float)) ** exponent).sum(1)
    return s ** (-1.0 / exponent)


def top_radius(d: np.ndarray, equatorial: float, polar: float, exponent: float) -> np.ndarray:
    """Spinning-top shape: (rho / a)^p + (|z| / c)^p = 1 in cylindrical coordinates; p < 2 sharpens the equatorial ridge."""
    rho = np.hypot(d[:, 0], d[:, 1])
    s = (rho / equatorial) ** exponent + (np.abs(d[:, 2]) / polar) ** exponent
    return s ** (-1.0 / exponent)


def multiscale_noise(d: np.ndarray, rng: np.random.Generator, octaves: int = 4,
                     base_frequency: float = 2.0, persistence: float = 0.5, waves: int = 12) -> np.ndarray:
    """Band-limited noise on the sphere, unit standard deviation: sums of plane waves sin(f w.d + phi)
    over random directions w, frequency doubling and amplitude scaled by ``persistence`` per octave."""
    total = np.zeros(len(d))
    for octave in range(octaves):
        w = rng.standard_normal((waves, 3))
        w /= np.linalg.norm(w, axis=1, keepdims=True)
        phase = rng.uniform(0, 2 * np.pi, waves)
        freq = base_frequency * 2**octave
        total += persistence**octave * np.sin(freq * (d @ w.T) + phase).sum(1) / np.sqrt(waves / 2)
    return total / np.sqrt(sum(persistence ** (2 * o) for o in range(octaves)))


def crater(d: np.ndarray, center, radius_rad: float, depth: float, rim: float = 0.2) -> np.ndarray:
    """Relative radius change of a bowl crater of angular radius ``radius_rad`` centred on unit ``center``.

    Profile in x = angle / radius: depth * (x^2 - 1) inside (a paraboloid bowl, -depth at
    the centre), a rim of height ``rim * depth`` at x = 1 decaying as exp(-((x - 1) / 0.25)^2).
    ``depth`` is a fraction of the local radius.
    """
    c = np.asarray(center, dtype=float)
    c /= np.linalg.norm(c)
    x = np.arccos(np.clip(d @ c, -1.0, 1.0)) / radius_rad
    bowl = np.where(x < 1.0, depth * (x * x - 1.0), 0.0)
    return bowl + rim * depth * np.exp(-(((x - 1.0) / 0.25) ** 2))


def crater_field(d: np.ndarray, rng: np.random.Generator, count: int, max_radius_rad: float,
                 depth_ratio: float = 0.15) -> np.ndarray:
    """Sum of ``count`` craters at random places with a power-law size distribution (cumulative N(>r) ~ r^-2)."""
    total = np.zeros(len(d))
    centers = rng.standard_normal((count, 3))
    u = rng.uniform(0.0, 1.0, count)
    radii = max_radius_rad * (0.15 + 0.85 * u) ** 2  # more small craters than large ones
    for c, r in zip(centers, radii):
        total += crater(d, c, r, depth_ratio * r)
    return total


def radial_mesh(radius: RadiusFn, subdivisions: int = 5) -> trimesh.Trimesh:
    """Watertight mesh of the star-shaped surface {r(d) d}, sampled on a subdivided icosahedron."""
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    d = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    return trimesh.Trimesh(d * radius(d)[:, None], sphere.faces, process=False)


def bennu(rng: np.random.Generator) -> trimesh.Trimesh:
    """Bennu: spinning top 565 x 535 x 508 m with a rounded ridge and large boulders (Benben, 22 m high).

    Lauretta et al. (2019), Nature 568, 55-60.
    """
    def r(d):
        base = top_radius(d, 275.0, 254.0, 1.6) * (1 + 0.027 * (d[:, 0] ** 2 - d[:, 1] ** 2))
        boulders = sum(0.05 * np.exp(-((np.arccos(np.clip(d @ c, -1, 1)) / 0.12) ** 2))
                       for c in ([0.5, -0.3, -0.8], [-0.6, 0.6, 0.3]))
        return base * (1 + 0.02 * multiscale_noise(d, rng) + crater_field(d, rng, 12, 0.35) + boulders)
    return radial_mesh(r)


def ryugu(rng: np.random.Generator) -> trimesh.Trimesh:
    """Ryugu: spinning top 1.04 x 1.02 x 0.88 km with a sharp equatorial ridge (Ryujin Dorsum).

    Watanabe et al. (2019), Science 364, 268-272.
    """
    def r(d):
        base = top_radius(d, 515.0, 440.0, 1.2)
        return base * (1 + 0.015 * multiscale_noise(d, rng) + crater_field(d, rng, 10, 0.4, 0.1))
    return radial_mesh(r)


def itokawa(rng: np.random.Generator) -> trimesh.Trimesh:
    """Itokawa: contact binary 535 m long, a larger "body" and a smaller "head" joined at a shallow neck.

    Fujiwara et al. (2006), Science 312, 1330-1334 (535 x 294 x 209 m); Demura et al. (2006).
    The lobes overlap as in the radar model of Ostro et al. (2004): an elongated body with a
    shallow neck, not two balls (their sizes fitted to that model's D2 shape distribution,
    ``prlearn.catalog.descriptor``, 0.04-0.06 from it against 0.07-0.09 for Gaspra).
    """
    def r(d):
        body = ellipsoid_radius(d, (214.0, 147.0, 131.0), (-40.0, 0.0, 0.0))
        head = ellipsoid_radius(d, (144.0, 131.0, 109.0), (132.0, 0.0, 5.0))
        k = 6.0  # smooth maximum: a neck instead of a crease
        return (body**k + head**k) ** (1.0 / k) * (1 + 0.02 * multiscale_noise(d, rng, base_frequency=3.0))
    return radial_mesh(r)


def eros(rng: np.random.Generator) -> trimesh.Trimesh:
    """Eros: elongated 34.4 x 11.2 x 11.2 km, bent, with the Himeros saddle on its concave side.

    Veverka et al. (2000), Science 289, 2088-2097; Thomas et al. (2002), Icarus 155.
    """
    def r(d):
        base = ellipsoid_radius(d, (17200.0, 5900.0, 5400.0))
        saddle = -0.28 * np.exp(-((np.arccos(np.clip(d @ np.array([0.15, -1.0, 0.1]) / 1.02, -1, 1)) / 0.35) ** 2))
        psyche = crater(d, (-0.1, 0.3, 1.0), 0.3, 0.1)
        return base * (1 + saddle + psyche + 0.02 * multiscale_noise(d, rng) + crater_field(d, rng, 15, 0.25))
    mesh = radial_mesh(r)
    v = mesh.vertices.copy()
    v[:, 1] += 1800.0 * ((v[:, 0] / 17200.0) ** 2 - 0.3)  # banana bend toward +y at the ends
    return trimesh.Trimesh(v, mesh.faces, process=False)


def vesta(rng: np.random.Generator) -> trimesh.Trimesh:
    """Vesta: oblate 572.6 x 557.2 x 446.4 km with the 500 km Rheasilvia basin and its central peak at the south pole.

    Russell et al. (2012), Science 336, 684-686; Schenk et al. (2012), Science 336, 694-697.
    """
    def r(d):
        base = ellipsoid_radius(d, (286300.0, 278600.0, 223200.0))
        south = np.array([0.0, 0.1, -1.0])
        basin = crater(d, south, 0.95, 0.11, rim=0.25)
        peak = 0.07 * np.exp(-((np.arccos(np.clip(d @ south / np.linalg.norm(south), -1, 1)) / 0.2) ** 2))
        veneneia = crater(d, (0.6, -0.3, -0.8), 0.6, 0.05)
        return base * (1 + basin + peak + veneneia + 0.01 * multiscale_noise(d, rng) + crater_field(d, rng, 20, 0.2, 0.1))
    return radial_mesh(r)


def gaspra(rng: np.random.Generator) -> trimesh.Trimesh:
    """Gaspra: irregular, faceted 18.2 x 10.5 x 8.9 km, with broad flat facets and a pointed end.

    Thomas et al. (1994), Icarus 107, 23-36.
    """
    def r(d):
        base = ellipsoid_radius(d, (9100.0, 5250.0, 4450.0))
        # Flat facets: clip the ellipsoid with planes n . x <= h (distance along d: h / (n . d)).
        for n, h in (([0.3, 1.0, 0.2], 4300.0), ([-0.2, -1.0, 0.4], 4500.0), ([0.8, 0.0, 0.6], 6200.0),
                     ([-0.7, 0.2, -0.7], 6000.0)):
            n = np.asarray(n) / np.linalg.norm(n)
            nd = d @ n
            plane = np.where(nd > 1e-6, h / np.maximum(nd, 1e-6), np.inf)
            base = -np.log(np.exp(-base / 400.0) + np.exp(-plane / 400.0)) * 400.0  # smooth minimum
        return base * (1 + 0.03 * multiscale_noise(d, rng, base_frequency=1.5) + crater_field(d, rng, 15, 0.25))
    return radial_mesh(r)


def steins(rng: np.random.Generator) -> trimesh.Trimesh:
    """Steins: "diamond" 6.67 x 5.81 x 4.47 km with the 2.1 km Diamond crater near the south pole.

    Keller et al. (2010), Science 327, 190-193.
    """
    def r(d):
        base = superellipsoid_radius(d, (3400.0, 2950.0, 2300.0), 1.45)
        diamond = crater(d, (0.1, 0.0, -1.0), 0.42, 0.2, rim=0.1)
        catena = sum(crater(d, c, 0.12, 0.1) for c in ([0.9, 0.3, 0.1], [0.8, 0.55, 0.15], [0.65, 0.75, 0.2]))
        return base * (1 + diamond + catena + 0.015 * multiscale_noise(d, rng) + crater_field(d, rng, 8, 0.2))
    return radial_mesh(r)


#: Builders in catalog order; each takes a Generator seeded from the catalog seed and its name.
ASTEROIDS = {
    "bennu": bennu,
    "ryugu": ryugu,
    "itokawa": itokawa,
    "eros": eros,
    "vesta": vesta,
    "gaspra": gaspra,
    "steins": steins,
}
