"""The seven built-in spacecraft, assembled from parts (metres, +z the main axis).

Dimensions are rounded public figures (NASA/JPL and APL mission fact sheets, as cited per
model); small appendages are simplified. The long booms and antennas of Cassini and Voyager
are included as thin cylinders: they are sub-pixel at partially resolved scale, but they set
the bounding sphere, and so how small the body appears at a given apparent extent, as they
do for the real spacecraft.
"""

from __future__ import annotations

import numpy as np

from prlearn.catalog.parts import Part, box, cone, cylinder, dish, panel
from prlearn.geometry.rotations import rotation_about_axis

X, Y, Z = np.eye(3)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _ring(n: int, radius: float, z: float, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)])


def cassini() -> list[Part]:
    """Cassini-Huygens: 6.8 m tall, 4 m high-gain antenna, three RTGs, Huygens probe (2.7 m) on the side,
    an 11 m magnetometer boom and three 10 m radio and plasma wave antennas.

    JPL, "Cassini Launch Press Kit" (1997): height 6.8 m, width 4 m, 11 m magnetometer boom;
    Gurnett et al. (2004), Space Sci. Rev. 114, 395-463: three 10 m electric antennas.
    """
    parts = [
        dish(4.0, 0.55, (0, 0, 3.1), Z),
        cylinder(1.0, (0, 0, 2.3), (0, 0, 3.1), "metal", sections=12),  # 12-bay electronics bus
        cylinder(0.85, (0, 0, -0.9), (0, 0, 2.3), "mli_foil"),  # propulsion module
        cylinder(0.7, (0, 0, -1.5), (0, 0, -0.9), "mli_foil"),  # lower equipment module
        cone(0.45, 0.8, (0, 0, -1.5), -Z, "black_paint"),  # main engine
        cylinder(1.35, (1.25, 0, 0.6), (1.9, 0, 0.6), "white_paint", sections=32),  # Huygens probe
    ]
    for p in _ring(3, 0.95, -1.2, phase=np.pi / 3):
        parts.append(cylinder(0.22, p, p + np.array([0.5 * p[0], 0.5 * p[1], -1.1]), "black_paint"))
    parts.append(cylinder(0.08, (0, 1.0, 2.6), (0, 12.0, 2.6), "metal", sections=6))  # magnetometer boom
    root = np.array([0.0, -0.5, 3.0])
    for direction in ((-0.85, -0.4, 0.35), (0.85, -0.4, 0.35), (0.0, -0.6, -0.8)):  # RPWS antennas
        parts.append(cylinder(0.03, root, root + 10.0 * _unit(direction), "metal", sections=6))
    return parts


def fuse() -> list[Part]:
    """FUSE (Far Ultraviolet Spectroscopic Explorer): bus under a tall instrument module, four panels.

    Moos et al. (2000), ApJ 538, L1; APL fact sheet: about 7.6 m long with the baffle,
    instrument module 3.9 m, spacecraft bus about 1.2 m.
    """
    parts = [
        box((1.3, 1.3, 1.2), (0, 0, -0.6), "mli_foil"),  # bus
        box((1.0, 1.0, 4.0), (0, 0, 2.0), "white_paint"),  # instrument module
        box((0.9, 0.9, 1.4), (0, 0, 4.7), "mli_foil"),  # baffle
        box((0.9, 0.05, 0.8), (0, 0.47, 5.6), "metal"),  # open aperture door
    ]
    for side in (1, -1):
        for z0 in (-0.3, 0.9):
            parts.append(panel(2.0, 1.1, (0, side * 0.65, z0), side * Y, X))
    return parts


def galileo() -> list[Part]:
    """Galileo: 4.8 m umbrella high-gain antenna, spun section, two RTG booms, despun probe section.

    JPL, "Galileo Jupiter Arrival Press Kit" (1995): 6.2 m tall (antenna to probe), 4.8 m HGA.
    """
    parts = [
        dish(4.8, 0.8, (0, 0, 2.6), Z, thickness=0.03, sections=18),  # 18-rib umbrella
        cylinder(0.25, (0, 0, 1.9), (0, 0, 2.6), "metal"),  # antenna mast
        cylinder(0.9, (0, 0, 0.8), (0, 0, 1.9), "mli_foil", sections=10),  # spun bus
        cylinder(0.55, (0, 0, -0.6), (0, 0, 0.8), "mli_foil"),  # despun section
        cone(0.65, 0.55, (0, 0, -0.6), -Z, "white_paint"),  # probe heat shield
        cylinder(0.3, (0, 0, -1.6), (0, 0, -1.15), "black_paint"),  # scan platform
    ]
    for side in (1, -1):
        root, tip = np.array([side * 0.9, 0, 1.2]), np.array([side * 3.0, 0, 0.6])
        parts.append(cylinder(0.06, root, tip, "metal", sections=8))
        parts.append(cylinder(0.22, tip, tip + np.array([side * 1.1, 0, -0.3]), "black_paint"))
    parts.append(cylinder(0.05, (0, 0.9, 1.3), (0, 3.2, 1.0), "metal", sections=8))  # science boom
    parts.append(box((0.5, 0.5, 0.4), (0, 3.3, 1.0), "black_paint"))
    return parts


def voyager() -> list[Part]:
    """Voyager: 3.7 m high-gain antenna over a ten-sided bus, RTG boom, science boom with scan platform,
    and the 13 m magnetometer boom.

    JPL, "Voyager Backgrounder" (1977): HGA 3.66 m; bus decagon 1.78 m across, 0.47 m tall;
    magnetometer boom 13 m.
    """
    parts = [
        dish(3.66, 0.5, (0, 0, 0.45), Z),
        cylinder(0.89, (0, 0, -0.24), (0, 0, 0.24), "mli_foil", sections=10),
        cylinder(0.4, (0, 0, -0.9), (0, 0, -0.24), "white_paint"),  # propellant tank
    ]
    parts.append(cylinder(0.05, (-0.8, 0, 0), (-3.2, 0, -0.5), "metal", sections=8))  # RTG boom
    for s in (0.45, 0.7, 0.95):
        c = np.array([-0.8, 0, 0]) + s * np.array([-2.4, 0, -0.5])
        parts.append(cylinder(0.2, c - (0.28, 0, 0), c + (0.28, 0, 0), "black_paint"))
    parts.append(cylinder(0.05, (0.8, 0, 0), (3.0, 0, 0.3), "metal", sections=8))  # science boom
    parts.append(box((0.7, 0.5, 0.6), (3.1, 0, 0.4), "black_paint"))  # scan platform
    root = np.array([0.0, -0.89, 0.0])
    parts.append(cylinder(0.06, root, root + 13.0 * _unit((0.0, -0.86, 0.51)), "metal", sections=6))  # magnetometer
    return parts


def hubble() -> list[Part]:
    """Hubble Space Telescope: 13.2 m x 4.2 m tube, two 2.45 x 7.56 m solar arrays, open aperture door.

    NASA, "Hubble Space Telescope Servicing Mission 3B Media Reference Guide" (2002).
    """
    parts = [
        cylinder(2.1, (0, 0, -6.6), (0, 0, -2.4), "metal", sections=32),  # aft shroud
        cylinder(2.0, (0, 0, -2.4), (0, 0, 6.6), "mli_foil", sections=32),  # light shield / forward shell
        cylinder(1.5, (2.05, 0, 8.1), (2.15, 0, 8.1), "mli_foil", sections=24),  # aperture door, open
    ]
    for side in (1, -1):
        # Arrays run alongside the tube, their 7.56 m length parallel to the optical axis.
        parts.append(cylinder(0.05, (0, side * 2.0, 0.3), (0, side * 3.7, 0.3), "metal", sections=8))
        parts.append(panel(7.56, 2.45, (0, side * 3.7, -3.5), Z, X, thickness=0.03))
        parts.append(cylinder(0.04, (0, side * 2.0, 4.5), (0, side * 2.9, 4.5), "metal", sections=8))
        parts.append(dish(1.3, 0.2, (0, side * 2.9, 4.5), (1, 0, 0)))
    return parts


def maven() -> list[Part]:
    """MAVEN: 2.3 m cubic bus, 2 m high-gain antenna, gull-wing solar arrays spanning 11.4 m.

    NASA, "MAVEN Press Kit" (2013): bus 2.3 x 2.3 x 2 m, span 11.4 m, HGA 2 m.
    """
    parts = [
        box((2.3, 2.3, 2.0), (0, 0, 0), "mli_foil"),
        dish(2.0, 0.3, (0, 0, 1.0), Z),
        cylinder(0.05, (0, -1.15, -0.8), (0, -2.4, -1.6), "metal", sections=8),  # payload boom
        box((0.6, 0.5, 0.5), (0, -2.5, -1.7), "black_paint"),  # articulated payload platform
    ]
    for side in (1, -1):
        inner_root = np.array([side * 1.15, 0, 0])
        parts.append(panel(2.3, 2.2, inner_root, side * X, Z))
        tilt = rotation_about_axis(Y, np.array(-side * np.radians(20.0)))
        outer_dir = tilt @ (side * X)
        parts.append(panel(1.9, 2.2, inner_root + side * 2.3 * X, outer_dir, tilt @ Z))
    return parts


def dawn() -> list[Part]:
    """Dawn: 1.64 x 1.27 x 1.77 m bus, two 8.3 x 2.3 m solar wings (19.7 m span), 1.52 m HGA.

    JPL, "Dawn Launch Press Kit" (2007).
    """
    parts = [
        box((1.64, 1.27, 1.77), (0, 0, 0), "mli_foil"),
        dish(1.52, 0.25, (0.82, 0, 0.2), X),
        cylinder(0.2, (0, 0, -0.88), (0, 0, -1.1), "black_paint"),  # ion thruster
        cylinder(0.2, (0.5, 0, -0.88), (0.5, 0, -1.05), "black_paint"),
        cylinder(0.2, (-0.5, 0, -0.88), (-0.5, 0, -1.05), "black_paint"),
    ]
    for side in (1, -1):
        parts.append(cylinder(0.05, (0, side * 0.63, 0), (0, side * 1.5, 0), "metal", sections=8))
        parts.append(panel(8.3, 2.3, (0, side * 1.5, 0), side * Y, X))
    return parts


#: Builders in catalog order (labels 0-6 after the asteroids sort, see ``prlearn.catalog``).
SATELLITES = {
    "cassini": cassini,
    "fuse": fuse,
    "galileo": galileo,
    "voyager": voyager,
    "hubble": hubble,
    "maven": maven,
    "dawn": dawn,
}
