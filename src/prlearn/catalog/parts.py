"""Watertight primitive parts that satellites are assembled from (metres, object frame).

Every part is a closed triangle mesh tagged with a material name (see
``prlearn.render.materials`` for what each name renders as) and a nominal density, used
only to place the assembled spacecraft's origin at its centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

#: Nominal bulk densities (kg/m^3) of a part's enclosing volume, by material. Rough values:
#: they set the centre of mass, which for every built-in spacecraft lies inside the bus.
DENSITY_KG_M3 = {
    "mli_foil": 150.0,
    "white_paint": 150.0,
    "black_paint": 1500.0,  # RTGs and engines: dense
    "solar_cell": 60.0,
    "dish": 40.0,
    "metal": 300.0,
}


@dataclass(frozen=True)
class Part:
    """A closed mesh in the object frame with the name of its material."""

    mesh: trimesh.Trimesh
    material: str

    @property
    def mass_kg(self) -> float:
        return float(abs(self.mesh.volume) * DENSITY_KG_M3[self.material])


def _frame(axis: np.ndarray) -> np.ndarray:
    """3x3 rotation whose third column is the unit vector ``axis``."""
    z = np.asarray(axis, dtype=float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _transform(center, axis=(0.0, 0.0, 1.0)) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = _frame(np.asarray(axis, dtype=float))
    t[:3, 3] = center
    return t


def box(size, center, material: str, rotation: np.ndarray | None = None) -> Part:
    """Box with edge lengths ``size`` (x, y, z) centred at ``center``, optionally rotated."""
    t = np.eye(4)
    if rotation is not None:
        t[:3, :3] = rotation
    t[:3, 3] = center
    return Part(trimesh.creation.box(extents=size, transform=t), material)


def cylinder(radius: float, start, end, material: str, sections: int = 24) -> Part:
    """Closed cylinder of ``radius`` between points ``start`` and ``end``."""
    return Part(trimesh.creation.cylinder(radius=radius, segment=[start, end], sections=sections), material)


def cone(radius: float, height: float, base_center, axis, material: str, sections: int = 24) -> Part:
    """Closed cone with its base disc at ``base_center`` and apex ``height`` along ``axis``."""
    return Part(trimesh.creation.cone(radius=radius, height=height, sections=sections,
                                      transform=_transform(base_center, axis)), material)


def dish(diameter: float, depth: float, vertex, axis, material: str = "dish",
         thickness: float = 0.04, sections: int = 32) -> Part:
    """Paraboloidal antenna reflector: a shell of ``thickness``, opening toward ``axis``.

    The reflector surface is z = depth * (rho / R)^2 for rho <= R (R = diameter / 2), its
    vertex at ``vertex``. Built by revolving the closed shell profile about the axis.
    """
    radius = diameter / 2.0
    rho = np.linspace(0.0, radius, 12)
    inner = np.column_stack([rho, depth * (rho / radius) ** 2])
    outer = inner[::-1] - np.array([0.0, thickness])
    profile = np.vstack([inner, outer, inner[:1]])
    mesh = trimesh.creation.revolve(profile, sections=sections)
    if mesh.volume < 0:
        mesh.invert()
    mesh.apply_transform(_transform(vertex, axis))
    return Part(mesh, material)


def panel(length: float, width: float, root, direction, normal, material: str = "solar_cell",
          thickness: float = 0.03) -> Part:
    """Flat solar panel: ``length`` along unit ``direction`` from ``root``, ``width`` across, facing ``normal``."""
    d = np.asarray(direction, dtype=float)
    d /= np.linalg.norm(d)
    n = np.asarray(normal, dtype=float)
    n = n - d * (n @ d)
    n /= np.linalg.norm(n)
    rot = np.column_stack([d, np.cross(n, d), n])
    center = np.asarray(root, dtype=float) + d * length / 2.0
    return box((length, width, thickness), center, material, rotation=rot)


def assemble(parts: list[Part]) -> tuple[trimesh.Trimesh, np.ndarray, tuple[str, ...]]:
    """Concatenate parts into one mesh with its origin moved to the centre of mass.

    Returns the mesh, a per-face material index and the material names it indexes.
    """
    names = tuple(sorted({p.material for p in parts}))
    masses = np.array([p.mass_kg for p in parts])
    centers = np.array([p.mesh.center_mass for p in parts])
    com = (masses[:, None] * centers).sum(axis=0) / masses.sum()
    mesh = trimesh.util.concatenate([p.mesh for p in parts])
    mesh.apply_translation(-com)
    face_material = np.concatenate(
        [np.full(len(p.mesh.faces), names.index(p.material), dtype=np.int32) for p in parts]
    )
    return mesh, face_material, names
