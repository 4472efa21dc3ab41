"""Held-out objects for novelty detection: procedural spacecraft and asteroids not in the 14.

A recogniser trained on the built-in catalog never sees these; the novelty evaluation
renders them like any dataset (``catalog.path: novel``) and asks whether the network's
confidence tells them apart from known objects. They are built from the same parts and
base shapes as the catalog, so they differ in shape, not in rendering style; some are
deliberately close to a known object (Didymos is a spinning top like Bennu and Ryugu).
Dimensions are rounded public figures, cited per model.
"""

from __future__ import annotations

import numpy as np
import trimesh

from prlearn.catalog.asteroids import crater, crater_field, ellipsoid_radius, multiscale_noise, radial_mesh, top_radius
from prlearn.catalog.parts import Part, box, cylinder, dish, panel

X, Y, Z = np.eye(3)


def rosetta() -> list[Part]:
    """Rosetta: 2.8 x 2.1 x 2.0 m box, two 14 m solar wings (32 m span), 2.2 m steerable antenna.

    ESA, "Rosetta fact sheet" (2014).
    """
    parts = [box((2.8, 2.1, 2.0), (0, 0, 0), "mli_foil"), dish(2.2, 0.3, (1.4, 0, 0.3), X)]
    for side in (1, -1):
        parts.append(cylinder(0.05, (0, side * 1.05, 0), (0, side * 2.0, 0), "metal", sections=8))
        for k in range(5):  # five panels per wing
            parts.append(panel(2.75, 2.7, (0, side * (2.0 + 2.8 * k), 0), side * Y, X))
    return parts


def juno() -> list[Part]:
    """Juno: hexagonal 3.5 m body, three 8.9 m solar wings at 120 deg, 2.5 m high-gain antenna on top.

    NASA, "Juno Launch Press Kit" (2011).
    """
    parts = [cylinder(1.75, (0, 0, -0.8), (0, 0, 0.8), "mli_foil", sections=6), dish(2.5, 0.35, (0, 0, 0.8), Z)]
    for k in range(3):
        a = 2 * np.pi * k / 3
        d = np.array([np.cos(a), np.sin(a), 0.0])
        parts.append(panel(8.9, 2.65, 1.7 * d, d, Z))
    return parts


def new_horizons() -> list[Part]:
    """New Horizons: triangular 2.1 m body, 2.1 m high-gain antenna, one RTG on a short boom.

    NASA/APL, "New Horizons Launch Press Kit" (2006).
    """
    parts = [cylinder(1.2, (0, 0, -0.35), (0, 0, 0.35), "mli_foil", sections=3), dish(2.1, 0.3, (0, 0, 0.35), Z)]
    parts.append(cylinder(0.2, (-0.6, 0, 0), (-1.7, 0, 0), "black_paint", sections=12))
    return parts


def cubesat() -> list[Part]:
    """A 6U CubeSat (0.1 x 0.23 x 0.34 m) with four deployed 0.3 x 0.34 m panels, opening like a cross.

    CubeSat Design Specification rev. 14 (Cal Poly, 2020): 6U envelope.
    """
    parts = [box((0.1, 0.23, 0.34), (0, 0, 0), "black_paint")]
    for d in (Y, -Y):
        parts.append(panel(0.3, 0.34, 0.115 * d, d, X, thickness=0.005))
    for d in (X, -X):
        parts.append(panel(0.3, 0.34, 0.05 * d, d, Y, thickness=0.005))
    return parts


def didymos(rng: np.random.Generator) -> trimesh.Trimesh:
    """Didymos: spinning top 851 x 849 x 620 m with a mild ridge (close to Bennu and Ryugu on purpose).

    Daly et al. (2023), Nature 616, 443-447.
    """
    def r(d):
        base = top_radius(d, 425.0, 310.0, 1.8)
        return base * (1 + 0.02 * multiscale_noise(d, rng) + crater_field(d, rng, 10, 0.3))
    return radial_mesh(r)


def lutetia(rng: np.random.Generator) -> trimesh.Trimesh:
    """Lutetia: 121 x 101 x 75 km, one flat side and the large Massilia concavity.

    Sierks et al. (2011), Science 334, 487-490.
    """
    def r(d):
        base = ellipsoid_radius(d, (60500.0, 50500.0, 37500.0))
        massilia = crater(d, (0.3, -0.9, 0.3), 0.7, 0.12)
        return base * (1 + massilia + 0.02 * multiscale_noise(d, rng) + crater_field(d, rng, 12, 0.3))
    return radial_mesh(r)


def mathilde(rng: np.random.Generator) -> trimesh.Trimesh:
    """Mathilde: 66 x 48 x 46 km with several giant craters as large as its radius.

    Veverka et al. (1997), Science 278, 2109-2114.
    """
    def r(d):
        base = ellipsoid_radius(d, (33000.0, 24000.0, 23000.0))
        giants = sum(crater(d, c, 0.8, 0.15) for c in ([1.0, 0.2, 0.3], [-0.3, 1.0, -0.2], [-0.5, -0.4, -1.0]))
        return base * (1 + giants + 0.02 * multiscale_noise(d, rng))
    return radial_mesh(r)


def ida(rng: np.random.Generator) -> trimesh.Trimesh:
    """Ida: elongated, bent 59.8 x 25.4 x 18.6 km, like a croissant.

    Thomas et al. (1996), Icarus 120, 20-32.
    """
    def r(d):
        base = ellipsoid_radius(d, (29900.0, 12700.0, 9300.0))
        return base * (1 + 0.03 * multiscale_noise(d, rng, base_frequency=1.5) + crater_field(d, rng, 15, 0.25))
    mesh = radial_mesh(r)
    v = mesh.vertices.copy()
    v[:, 2] += 6000.0 * ((v[:, 0] / 29900.0) ** 2 - 0.3)  # bend toward +z at both ends
    return trimesh.Trimesh(v, mesh.faces, process=False)


NOVEL_SATELLITES = {"rosetta": rosetta, "juno": juno, "new_horizons": new_horizons, "cubesat": cubesat}
NOVEL_ASTEROIDS = {"didymos": didymos, "lutetia": lutetia, "mathilde": mathilde, "ida": ida}
