"""Random procedural objects for outlier exposure: neither the 14 catalog objects nor the held-out ones.

Outlier exposure (Hendrycks, Mazeika and Dietterich 2019, "Deep anomaly detection with
outlier exposure", ICLR) trains a recogniser to be unsure on images of objects it must
not know, so that confidence scores separate unseen objects from known ones. The
outliers here are drawn at random from the same vocabulary as the catalog (boxes and
prisms, solar wings, dishes and booms; triaxial, superquadric, spinning-top and
contact-binary bodies with noise and craters), each from its own seed, so they teach
"a spacecraft or asteroid that is not one of the 14" without copying any held-out
object of :mod:`prlearn.catalog.novel`, which stays a fair test. A draw closer than
``MIN_DISTANCE`` in D2 shape signature (:mod:`prlearn.catalog.descriptor`) to any
catalog or held-out object is rejected and drawn again: an outlier that is a near-copy of
Bennu would teach the network to doubt Bennu, and one that is a near-copy of Didymos
would leak the novelty test. Sizes are arbitrary: renders scale every object to a
sampled apparent extent.
"""

from __future__ import annotations

import numpy as np
import trimesh

from prlearn.catalog.asteroids import (
    crater_field,
    ellipsoid_radius,
    multiscale_noise,
    radial_mesh,
    superellipsoid_radius,
    top_radius,
)
from prlearn.catalog.descriptor import d2_descriptor, l1_distances
from prlearn.catalog.parts import Part, assemble, box, cylinder, dish, panel
from prlearn.errors import PrlearnError

#: Least D2 signature distance from an outlier to every reference object: about 3x the
#: spread of resampling one mesh (up to 0.06), below the closest pair of the 14 catalog
#: objects (Voyager and Hubble, 0.19).
MIN_DISTANCE = 0.15
#: Draws per outlier before giving up (a rejection is rare for spacecraft, common for spinning tops).
MAX_DRAWS = 50

#: Bus surface materials a random spacecraft picks from.
BUS_MATERIALS = ("mli_foil", "white_paint", "black_paint", "metal")


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _bus(rng: np.random.Generator) -> tuple[Part, np.ndarray]:
    """A box or an n-sided prism about z; returns the part and its half-extents (x, y, z), metres."""
    material = str(rng.choice(BUS_MATERIALS))
    if rng.uniform() < 0.6:
        size = rng.uniform(0.8, 3.0, 3)
        return box(size, (0, 0, 0), material), size / 2
    radius, height = rng.uniform(0.5, 1.5), rng.uniform(0.6, 3.5)
    sides = int(rng.choice([3, 4, 5, 6, 8, 10, 24]))
    part = cylinder(radius, (0, 0, -height / 2), (0, 0, height / 2), material, sections=sides)
    return part, np.array([radius, radius, height / 2])


def _wings(rng: np.random.Generator, half: np.ndarray) -> list[Part]:
    """0-4 solar wings of 1-4 panels each, spread evenly about z from the bus side, on optional yokes."""
    count = int(rng.choice([0, 1, 2, 2, 2, 3, 4]))
    if count == 0:
        return []
    length, width = rng.uniform(1.0, 4.0) * half.max(), rng.uniform(0.5, 1.6) * half.max()
    segments, yoke = int(rng.integers(1, 5)), rng.uniform(0.0, 1.5) * half.max()
    tilt, start = rng.uniform(0, np.pi / 2), rng.uniform(0, 2 * np.pi)
    height = rng.uniform(-0.8, 0.8) * half[2]
    parts = []
    for k in range(count):
        a = start + 2 * np.pi * k / count
        d = np.array([np.cos(a), np.sin(a), 0.0])
        root = d * np.abs(half[:2] * d[:2]).max() + np.array([0, 0, height])
        if yoke > 0.05:
            parts.append(cylinder(0.04 * half.max(), root, root + yoke * d, "metal", sections=8))
        normal = np.cos(tilt) * np.array([0, 0, 1.0]) + np.sin(tilt) * np.cross([0, 0, 1.0], d)
        step = length / segments
        for s in range(segments):
            parts.append(panel(step * 0.97, width, root + (yoke + s * step) * d, d, normal))
    return parts


def _surface_point(half: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Where the ray from the bus centre along unit ``direction`` leaves the box of half-extents ``half``."""
    return direction * np.min(half / np.maximum(np.abs(direction), 1e-9))


def _appendages(rng: np.random.Generator, half: np.ndarray) -> list[Part]:
    """An optional dish and 0-3 booms (some with an end mass: instrument, RTG or magnetometer)."""
    parts = []
    if rng.uniform() < 0.7:
        axis = _unit(rng.standard_normal(3))
        vertex = _surface_point(half, axis)
        diameter = rng.uniform(0.5, 2.0) * half.max() * 2
        parts.append(dish(diameter, rng.uniform(0.08, 0.25) * diameter, vertex, axis))
    for _ in range(int(rng.integers(0, 4))):
        d = _unit(rng.standard_normal(3))
        root = _surface_point(half, d)
        end = root + d * rng.uniform(0.8, 4.0) * half.max()
        parts.append(cylinder(rng.uniform(0.02, 0.08) * half.max(), root, end, "metal", sections=8))
        if rng.uniform() < 0.5:
            parts.append(box(rng.uniform(0.15, 0.5, 3) * half.max(), end, str(rng.choice(BUS_MATERIALS))))
    return parts


def random_satellite(rng: np.random.Generator) -> list[Part]:
    """A random spacecraft: bus, solar wings, dish and booms, every size and count drawn from ``rng``."""
    bus, half = _bus(rng)
    return [bus, *_wings(rng, half), *_appendages(rng, half)]


def _random_base(rng: np.random.Generator):
    """A random star-shaped base radius function r(d): triaxial, superquadric, spinning top or contact binary."""
    a = 1.0
    b = a * rng.uniform(0.45, 1.0)
    c = b * rng.uniform(0.55, 1.0)
    shape = rng.choice(["ellipsoid", "superquadric", "top", "binary"])
    if shape == "ellipsoid":
        return lambda d: ellipsoid_radius(d, (a, b, c))
    if shape == "superquadric":
        exponent = rng.uniform(1.2, 3.0)
        return lambda d: superellipsoid_radius(d, (a, b, c), exponent)
    if shape == "top":
        polar, exponent = rng.uniform(0.7, 0.95), rng.uniform(1.1, 2.0)
        return lambda d: top_radius(d, 1.0, polar, exponent)
    ratio, k = rng.uniform(0.4, 0.9), rng.uniform(4.0, 10.0)
    big = 0.6 * np.array([a, b, c])
    small = big * ratio
    return lambda d: (ellipsoid_radius(d, big, (-0.35, 0, 0)) ** k
                      + ellipsoid_radius(d, small, (0.35 + 0.5 * ratio, 0, 0)) ** k) ** (1.0 / k)


def random_asteroid(rng: np.random.Generator) -> trimesh.Trimesh:
    """A random asteroid: a random base shape with 1-5 % multi-scale noise and 0-25 craters."""
    base = _random_base(rng)
    noise, frequency = rng.uniform(0.01, 0.05), rng.uniform(1.5, 3.0)
    craters, largest = int(rng.integers(0, 26)), rng.uniform(0.15, 0.45)

    def r(d):
        return base(d) * (1 + noise * multiscale_noise(d, rng, base_frequency=frequency)
                          + crater_field(d, rng, craters, largest))
    return radial_mesh(r)


def _draw(kind: str, rng: np.random.Generator) -> tuple[trimesh.Trimesh, np.ndarray, tuple[str, ...]]:
    """One random object as (mesh with its origin at the centre of mass, face materials, material names)."""
    if kind == "satellite":
        return assemble(random_satellite(rng))
    mesh = random_asteroid(rng)
    mesh.apply_translation(-mesh.center_mass)
    return mesh, np.zeros(len(mesh.faces), dtype=np.int32), ("regolith",)


def outlier_object(name: str, rng: np.random.Generator, reference: np.ndarray
                   ) -> tuple[str, trimesh.Trimesh, np.ndarray, tuple[str, ...]]:
    """The outlier ``name`` (``outlier_<kind>_<i>``): the first draw from ``rng`` whose D2 signature lies at
    least ``MIN_DISTANCE`` from every row of ``reference`` [M, 35]; returns (kind, mesh, face materials, names)."""
    kind = name.split("_")[1]
    for _ in range(MAX_DRAWS):
        mesh, face_material, materials = _draw(kind, rng)
        if l1_distances(d2_descriptor(mesh)[None], reference).min() >= MIN_DISTANCE:
            return kind, mesh, face_material, materials
    raise PrlearnError(f"catalog.path=outliers: no draw of {name} in {MAX_DRAWS} differs enough from the known objects")


def outlier_names(satellites: int, asteroids: int) -> tuple[str, ...]:
    """Names of the first outlier objects; ``outlier_satellite_03`` is always the same spacecraft."""
    return (tuple(f"outlier_satellite_{i:02d}" for i in range(satellites))
            + tuple(f"outlier_asteroid_{i:02d}" for i in range(asteroids)))


#: The default outlier-exposure set (``catalog.path: outliers``): 12 spacecraft and 12 asteroids.
OUTLIER_NAMES = outlier_names(24, 24)
