r"""COI offsets of convex primitives (ellipsoid, box, cylinder) in any attitude, by ray-cast quadrature.

Frame (the "sun frame" of every table here): OpenCV camera axes, orthographic view along
+z (so the direction toward the camera is v = (0, 0, -1)), the sun at phase g in the x-z
plane, s = (sin g, 0, -cos g), so it projects toward +x in the image. A primitive is
centred at the origin with attitude ``r_cam_obj`` (object -> camera frame rotation). The
offset is the 2-vector (x, y) from the centre of figure to the COI in the primitive's
length unit: x along the sun's projected direction, y across it, which is not zero in
general (an inclined ellipsoid's COI leaves the sun line).

Quadrature: the image plane is sampled on an N x N grid of cell centres over the
bounding disc; each ray is intersected analytically with the primitive (convex, so no
cast shadows: a point is lit iff mu0 = n·s > 0). Radiance laws as in
:mod:`prlearn.coi.sphere`. The hit normals do not depend on the phase, so one cast serves
every phase angle and law.

Closed form (uniform law, ellipsoid). The ellipsoid is E = A S with A = R diag(a, b, c)
and S the unit sphere. Normals map by A^-T, so its lit, visible part is the image under A
of the sphere's lit, visible part for the view v' = A^-1 v and the sun s' = A^-1 s, and
orthographic projection along v corresponds to projection along v'. A is affine, and
affine maps carry centroids of uniform regions to centroids, hence

    offset = P_xy( A * u(g') * unit(s'_perp) ),   g' = angle(v', s'),

with u the uniform sphere offset 4 (1 - cos g') / (3 pi) and s'_perp the part of s'
perpendicular to v'. Since A s' = s and A v' is parallel to v, A s'_perp projects onto the
sun's image direction: a uniformly bright ellipsoid's COI always lies on the sun line, at
any attitude (the Lambert and Lommel-Seeliger ones leave it). :func:`ellipsoid_uniform_offset` implements it; the tests check the
ray-cast quadrature against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from prlearn.coi.sphere import Law, check_phase, law_weights
from prlearn.errors import require


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _half_turns() -> np.ndarray:
    """The rotation group D2 of a box or triaxial ellipsoid: identity and half turns about x, y, z."""
    return np.stack([np.eye(3), np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1]), np.diag([-1.0, -1, 1])])


def _axial_symmetry(steps: int = 24) -> np.ndarray:
    """Turns about z in ``steps`` equal steps, with and without a half turn about x (a cylinder's D_inf, sampled)."""
    a = 2 * np.pi * np.arange(steps) / steps
    c, s, z, o = np.cos(a), np.sin(a), np.zeros(steps), np.ones(steps)
    turns = np.stack([np.stack([c, -s, z], 1), np.stack([s, c, z], 1), np.stack([z, z, o], 1)], axis=1)
    return np.concatenate([turns, turns @ np.diag([1.0, -1, -1])])


@dataclass(frozen=True)
class Ellipsoid:
    """Triaxial ellipsoid x²/a² + y²/b² + z²/c² <= 1 (object frame), semi-axes in length units."""

    semi_axes: tuple[float, float, float] = (1.0, 0.7, 0.5)

    @property
    def symmetry(self) -> np.ndarray:
        """Object-frame rotations [S, 3, 3] that map the shape onto itself (used by tables)."""
        return _half_turns()

    @property
    def bounding_radius(self) -> float:
        return float(max(self.semi_axes))

    def intersect(self, origins: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First hits of rays origins [N, 3] + t direction [3] (object frame): hit mask [N] and unit normals."""
        a = np.asarray(self.semi_axes, dtype=float)
        o, d = origins / a, direction / a
        qa, qb, qc = d @ d, o @ d, np.einsum("ij,ij->i", o, o) - 1.0
        disc = qb * qb - qa * qc
        hit = disc > 0
        t = (-qb - np.sqrt(np.maximum(disc, 0.0))) / qa
        p = origins + t[:, None] * direction
        return hit, _unit(p / a**2)


@dataclass(frozen=True)
class Box:
    """Rectangular box |x| <= hx, |y| <= hy, |z| <= hz (object frame), half-extents in length units."""

    half_extents: tuple[float, float, float] = (1.0, 0.6, 0.4)

    @property
    def symmetry(self) -> np.ndarray:
        """Object-frame rotations [S, 3, 3] that map the shape onto itself (used by tables)."""
        return _half_turns()

    @property
    def bounding_radius(self) -> float:
        return float(np.linalg.norm(self.half_extents))

    def intersect(self, origins: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Slab method: entry parameter is the largest per-axis entry; its axis gives the face normal."""
        h = np.asarray(self.half_extents, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-h - origins) / direction, (h - origins) / direction
        t_in, t_out = np.minimum(t1, t2), np.maximum(t1, t2)
        t_in = np.where(np.isnan(t_in), -np.inf, t_in)
        t_out = np.where(np.isnan(t_out), np.inf, t_out)
        entry, leave = t_in.max(axis=1), t_out.min(axis=1)
        hit = np.isfinite(entry) & (entry <= leave)
        axis = np.argmax(t_in, axis=1)
        normals = np.zeros_like(origins)
        normals[np.arange(len(origins)), axis] = -np.sign(direction[axis])
        return hit, normals


@dataclass(frozen=True)
class Cylinder:
    """Closed circular cylinder x² + y² <= r², |z| <= h (object frame), in length units."""

    radius: float = 0.5
    half_length: float = 1.0

    @property
    def symmetry(self) -> np.ndarray:
        """Object-frame rotations [S, 3, 3] that map the shape onto itself (used by tables)."""
        return _axial_symmetry()

    @property
    def bounding_radius(self) -> float:
        return float(np.hypot(self.radius, self.half_length))

    def intersect(self, origins: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Entry into the intersection of the infinite tube and the z slab; side or cap normal."""
        ox, oy, oz = origins.T
        dx, dy, dz = direction
        qa = dx * dx + dy * dy
        qb, qc = ox * dx + oy * dy, ox * ox + oy * oy - self.radius**2
        if qa < 1e-15:  # rays along the axis: inside the tube or not
            side_in = np.where(qc <= 0, -np.inf, np.inf)
            side_out = np.where(qc <= 0, np.inf, -np.inf)
        else:
            disc = qb * qb - qa * qc
            root = np.sqrt(np.maximum(disc, 0.0))
            side_in = np.where(disc > 0, (-qb - root) / qa, np.inf)
            side_out = np.where(disc > 0, (-qb + root) / qa, -np.inf)
        if abs(dz) < 1e-15:
            cap_in = np.where(np.abs(oz) <= self.half_length, -np.inf, np.inf)
            cap_out = -cap_in
        else:
            t1, t2 = (-self.half_length - oz) / dz, (self.half_length - oz) / dz
            cap_in, cap_out = np.minimum(t1, t2), np.maximum(t1, t2)
        entry, leave = np.maximum(side_in, cap_in), np.minimum(side_out, cap_out)
        hit = np.isfinite(entry) & (entry <= leave)
        p = origins + np.where(np.isfinite(entry), entry, 0.0)[:, None] * direction
        side = np.stack([p[:, 0], p[:, 1], np.zeros(len(p))], axis=1) / self.radius
        cap = np.zeros_like(p)
        cap[:, 2] = -np.sign(dz) if abs(dz) >= 1e-15 else 0.0
        return hit, np.where((side_in >= cap_in)[:, None], side, cap)


Primitive = Ellipsoid | Box | Cylinder


@dataclass(frozen=True)
class SilhouetteSamples:
    """Ray-cast hits of one attitude: image points (x, y) [K, 2], camera-frame normals [K, 3], cell area."""

    xy: np.ndarray
    normals: np.ndarray
    cell_area: float


def cast(primitive: Primitive, r_cam_obj: np.ndarray, resolution: int = 256) -> SilhouetteSamples:
    """Orthographic cast along +z (sun frame) of ``primitive`` at attitude ``r_cam_obj`` on an N x N grid."""
    require(resolution >= 8, f"resolution: need >= 8 rays across, got {resolution}")
    rho = primitive.bounding_radius * 1.001
    h = 2 * rho / resolution
    centres = -rho + h * (np.arange(resolution) + 0.5)
    x, y = np.meshgrid(centres, centres, indexing="xy")
    origins_cam = np.stack([x.ravel(), y.ravel(), np.full(x.size, -2 * rho)], axis=1)
    r = np.asarray(r_cam_obj, dtype=float)
    hit, normals_obj = primitive.intersect(origins_cam @ r, r.T @ np.array([0.0, 0.0, 1.0]))
    return SilhouetteSamples(origins_cam[hit, :2], normals_obj[hit] @ r.T, h * h)


def _radiance(weights: dict[str, float], mu0: np.ndarray, mu: np.ndarray) -> np.ndarray:
    lit = mu0 > 0
    out = np.zeros_like(mu0)
    for name, w in weights.items():
        value = {"uniform": 1.0, "lambert": mu0}.get(name)
        out += w * (value if value is not None else mu0 / np.maximum(mu0 + mu, 1e-300))
    return np.where(lit, out, 0.0)


def sun_frame_sun(phase_rad: np.ndarray) -> np.ndarray:
    """Sun directions [..., 3] of the sun frame: (sin g, 0, -cos g)."""
    g = np.asarray(phase_rad, dtype=float)
    return np.stack([np.sin(g), np.zeros_like(g), -np.cos(g)], axis=-1)


def samples_offsets(samples: SilhouetteSamples, phase_rad, law: Law, strict: bool = True) -> np.ndarray:
    """COI offsets [P, 2] (length units, sun frame) of cast samples at phase angles [P].

    Where nothing lit is visible (a box can turn only dark faces to the camera) the COI is
    undefined: a one-line error, or NaN with ``strict=False`` (for tables).
    """
    weights = law_weights(law)
    g = np.atleast_1d(check_phase(phase_rad))
    mu = -samples.normals[:, 2]
    out = np.full((len(g), 2), np.nan)
    for i, s in enumerate(sun_frame_sun(g)):
        radiance = _radiance(weights, samples.normals @ s, mu)
        flux = radiance.sum()
        if flux <= 0 and not strict:
            continue
        require(flux > 0, f"phase_rad: nothing lit is visible at {np.degrees(g[i]):.4g} deg at this attitude "
                          "and resolution; the COI is undefined")
        out[i] = radiance @ samples.xy / flux
    return out


def primitive_offset(primitive: Primitive, r_cam_obj: np.ndarray, phase_rad, law: Law,
                     resolution: int = 256) -> np.ndarray:
    """COI offset [P, 2] of ``primitive`` at attitude ``r_cam_obj`` (sun frame), by ray-cast quadrature."""
    return samples_offsets(cast(primitive, r_cam_obj, resolution), phase_rad, law)


def ellipsoid_uniform_offset(semi_axes, r_cam_obj: np.ndarray, phase_rad) -> np.ndarray:
    """Closed-form uniform-law COI offset [..., 2] of an ellipsoid (sun frame; module docstring)."""
    g = check_phase(phase_rad)
    a = np.asarray(r_cam_obj, dtype=float) @ np.diag(np.asarray(semi_axes, dtype=float))
    a_inv = np.linalg.inv(a)
    v = a_inv @ np.array([0.0, 0.0, -1.0])
    s = sun_frame_sun(g) @ a_inv.T
    v_hat = v / np.linalg.norm(v)
    s_perp = s - (s @ v_hat)[..., None] * v_hat
    cos_g = (s @ v_hat) / np.linalg.norm(s, axis=-1)
    norm = np.linalg.norm(s_perp, axis=-1, keepdims=True)
    direction = np.where(norm > 1e-15, s_perp / np.maximum(norm, 1e-300), 0.0)
    offset = 4.0 * (1.0 - cos_g) / (3.0 * np.pi)
    return (offset[..., None] * direction @ a.T)[..., :2]
