"""A user's mesh from one catalog YAML entry: read, repaired, scaled to metres, centred, reported.

Every script that takes a user mesh reads it through :func:`prlearn.catalog.load_catalog`,
which reads each entry here, so a mesh means the same object in a render, a pose target,
a silhouette study, a repeatability study and a keypoint graph. The keys of an entry
besides ``name`` and ``kind``:

- ``mesh``: a file trimesh reads (OBJ, STL, PLY, OFF, glTF, ...); a PDS shape model ``.tab``
  is read as OBJ text, as its label states. Or ``parts``: a list of ``{mesh, material}``,
  one file per part (for STL, which has no groups).
- at most one size: ``units`` (``m``, ``km``, ``cm``, ``mm``: the file's length unit; or the
  length one file unit stands for, ``"0.17 m"`` for a 1:170 print in millimetres),
  ``span_m`` (the largest distance between two points of the object: tip to tip of a solar
  array, the length of an elongated asteroid) or ``diameter_m`` (the volume-equivalent
  diameter (6 V / pi)^(1/3), closed meshes only). Without one the file is taken to be in
  metres. A length is a number of metres or a string with a unit (``"0.565 km"``).
- ``material``: one material name (:mod:`prlearn.catalog.materials`) for the whole object,
  or a mapping from the part names in the file (OBJ groups ``g`` or objects ``o``, glTF
  nodes) to material names, with ``default`` for the parts it does not name.
- ``regions``: materials by place, for a file with no parts (a printable STL): a list of
  ``{material, beyond_m: R}`` (faces whose centre is farther than R from the centre of mass:
  the solar arrays of a spacecraft whose bus fits in R) or ``{material, box_m: [[x0, y0, z0],
  [x1, y1, z1]]}`` (faces whose centre is in the box), in metres after scaling and centring,
  applied in order after ``material``.

Repairs, each stated in the object's one-line summary (logged at INFO, once per file and
entry in a process): vertices at the same position merged (STL files are triangle soups),
degenerate and duplicate faces dropped; a closed mesh turned outward body by body
(``trimesh.repair.fix_normals``), since the renderer's BSDFs are one-sided; an open surface,
whose outside cannot be told from its inside, marked ``two_sided`` (Mitsuba's ``twosided``
BSDF). The origin is then moved to the centre of mass: the volume centroid of a closed
mesh, else the area centroid of the surface. A span implausible for the kind (a spacecraft
under 10 cm or over 1 km, an asteroid under 1 m or over 1000 km) is logged as a warning:
that is what a missing ``units`` key looks like.
"""

from __future__ import annotations

import functools
import json
import logging
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

from prlearn.catalog.materials import DEFAULT_MATERIAL, check_material
from prlearn.errors import PrlearnError, first_line, require

log = logging.getLogger(__name__)

#: Length units a file may be stored in, in metres.
LENGTH_UNITS = {"m": 1.0, "km": 1e3, "cm": 1e-2, "mm": 1e-3}
#: The keys that set an object's size; an entry gives at most one.
SIZE_KEYS = ("units", "span_m", "diameter_m")
#: Spans the renderer can hold: Mitsuba traces in float32, whose squares overflow beyond about 1e19, and the camera
#: stands at tens of spans for the dataset's extents.
RENDERABLE_SPAN_M = (1e-6, 1e12)
#: Part sizes (file units) at which trimesh's absolute cleaning tolerances (1e-8) are cleaned as they are.
CLEAN_AS_IS = (1e-3, 1e6)
#: The keys of an entry read here (``name`` and ``kind`` are read by the catalog).
ENTRY_KEYS = ("mesh", "parts", "material", "regions") + SIZE_KEYS
#: How a region selects faces (by the face's centre, metres about the centre of mass).
REGION_SELECTORS = ("beyond_m", "box_m")
#: File extensions trimesh does not know, and the format they hold.
READ_AS = {".tab": "obj"}
#: Spans (m) outside which an object of each kind is reported as implausibly sized.
PLAUSIBLE_SPAN_M = {"satellite": (0.1, 1e3), "asteroid": (1.0, 1e6)}
_LENGTH = re.compile(r"\s*([-+0-9.eE]+)\s*([a-z]+)\s*")


@dataclass(frozen=True)
class UserMesh:
    """A user object's surface in metres, origin at the centre of mass, with per-face material indices."""

    mesh: trimesh.Trimesh
    face_material: np.ndarray
    material_names: tuple[str, ...]
    two_sided: bool
    summary: str


def parse_length(value, where: str) -> float:
    """A positive length in metres from a number (metres) or a string such as ``"565 m"`` or ``"0.565 km"``."""
    if isinstance(value, str):
        match = _LENGTH.fullmatch(value)
        require(match is not None and match[2] in LENGTH_UNITS,
                f"{where}: a length is a number of metres or a number and a unit {list(LENGTH_UNITS)}, got {value!r}")
        try:
            value = float(match[1]) * LENGTH_UNITS[match[2]]
        except ValueError:
            raise PrlearnError(f"{where}: {match[1]!r} is not a number, in {value!r}") from None
    require(isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value) and value > 0,
            f"{where}: must be a positive length (metres, or a string such as '565 m'), got {value!r}")
    return float(value)


def span(vertices: np.ndarray) -> float:
    """The largest distance between two of ``vertices`` [V, 3]: the diameter of their convex hull."""
    points = np.asarray(vertices, dtype=float)
    try:
        points = points[ConvexHull(points).vertices]
    except (QhullError, ValueError):  # flat or degenerate: every vertex is a candidate
        pass
    best = 0.0
    for start in range(0, len(points), 2048):
        block = points[start:start + 2048]
        best = max(best, float((((block[:, None, :] - points[None, :, :]) ** 2).sum(-1)).max()))
    return float(np.sqrt(best))


def _read_parts(path: Path, where: str) -> dict[str, trimesh.Trimesh]:
    """The triangles of one file by part name (OBJ groups or objects, scene nodes; '' for a file of one part)."""
    require(path.is_file(), f"{where}: file not found: {path}")
    try:
        loaded = trimesh.load(path, file_type=READ_AS.get(path.suffix.lower()), process=False,
                              split_groups=True, group_material=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        hint = f" ({path.suffix} is read as {READ_AS[path.suffix.lower()].upper()})" if path.suffix.lower() in READ_AS else ""
        raise PrlearnError(f"{where}: cannot read {path}{hint}: {first_line(exc)}") from None
    if isinstance(loaded, trimesh.Trimesh):
        parts = {"": loaded}
    elif isinstance(loaded, trimesh.Scene):
        parts = {}
        for node in loaded.graph.nodes_geometry:
            transform, geometry = loaded.graph[node]
            if isinstance(loaded.geometry[geometry], trimesh.Trimesh):
                parts[str(node)] = loaded.geometry[geometry].copy().apply_transform(transform)
    else:
        parts = {}
    parts = {name: m for name, m in parts.items() if len(m.faces)}
    require(bool(parts), f"{where}: no triangles in {path}")
    for m in parts.values():
        require(np.isfinite(m.vertices).all(), f"{where}: NaN or infinite vertices in {path}")
    return parts


def _clean(mesh: trimesh.Trimesh, where: str) -> tuple[trimesh.Trimesh, int]:
    """Vertices at one position merged, degenerate and repeated faces dropped; returns the mesh and faces dropped.

    trimesh's merge and degeneracy tolerances are absolute (1e-8 in the file's units), which suits parts of
    :data:`CLEAN_AS_IS` across (the diagonal of their bounding box); a part outside that range (in nanometres, in
    light years) is cleaned at unit size and scaled back, so it keeps the faces it has.
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    size = float(np.linalg.norm(vertices.max(0) - vertices.min(0))) if len(vertices) else 0.0
    require(np.isfinite(size) and size > 0, f"{where}: every vertex of a part lies at one point; no surface to render")
    unit = 1.0 if CLEAN_AS_IS[0] <= size <= CLEAN_AS_IS[1] else size
    mesh = trimesh.Trimesh(vertices / unit, np.asarray(mesh.faces), process=False)
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    keep = mesh.nondegenerate_faces() & mesh.unique_faces()
    require(keep.any(), f"{where}: every face of a part has zero area (collinear or coincident vertices)")
    mesh.update_faces(keep)
    mesh.remove_unreferenced_vertices()
    if unit != 1.0:
        mesh.apply_scale(unit)
    return mesh, int((~keep).sum())


def _materials(spec, part_names: list[str], kind: str, where: str) -> list[str]:
    """The material of each part, from the entry's ``material`` (a name, or part name -> material)."""
    if not isinstance(spec, dict):
        return [check_material(DEFAULT_MATERIAL[kind] if spec is None else spec, f"{where}.material")] * len(part_names)
    unknown = sorted(set(spec) - {"default"} - set(part_names))
    named = [p for p in part_names if p]
    require(not unknown, f"{where}.material: no part(s) {unknown} in the mesh; its parts: {named or 'none (one part)'}")
    default = check_material(spec.get("default", DEFAULT_MATERIAL[kind]), f"{where}.material.default")
    return [check_material(spec[p], f"{where}.material.{p}") if p in spec else default for p in part_names]


def _parts(raw: dict, kind: str, where: str, base: Path) -> list[tuple[trimesh.Trimesh, str]]:
    """(mesh, material) per part, from ``mesh`` (parts named in the file) or ``parts`` (a file per part)."""
    require(("mesh" in raw) != ("parts" in raw), f"{where}: give either mesh (one file) or parts (a file per part)")
    if "mesh" in raw:
        by_name = _read_parts((base / str(raw["mesh"])).resolve(), f"{where}.mesh")
        return list(zip(by_name.values(), _materials(raw.get("material"), list(by_name), kind, where)))
    items = raw["parts"]
    require(isinstance(items, list) and items, f"{where}.parts: must be a non-empty list of {{mesh, material}}")
    out = []
    for i, item in enumerate(items):
        at = f"{where}.parts[{i}]"
        require(isinstance(item, dict) and "mesh" in item and set(item) <= {"mesh", "material"},
                f"{at}: must be a mapping with mesh and optionally material")
        material = check_material(item.get("material", raw.get("material", DEFAULT_MATERIAL[kind])), f"{at}.material")
        out += [(m, material) for m in _read_parts((base / str(item["mesh"])).resolve(), f"{at}.mesh").values()]
    return out


def _boundary_edges(mesh: trimesh.Trimesh) -> int:
    return len(trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1))


def _orient(mesh: trimesh.Trimesh) -> tuple[bool, str]:
    """Turn a closed mesh outward in place; returns (two-sided, what was done)."""
    if not mesh.is_watertight:
        return True, f"open surface ({_boundary_edges(mesh)} boundary edges): rendered two-sided"
    before = mesh.faces.copy()
    trimesh.repair.fix_normals(mesh, multibody=True)
    if not mesh.is_winding_consistent:
        return True, "closed, but its winding cannot be made consistent: rendered two-sided"
    flipped = int((mesh.faces != before).any(axis=1).sum())
    return False, f"closed; {flipped} inward-facing faces turned outward" if flipped else "closed, outward-facing"


def _scale(raw: dict, mesh: trimesh.Trimesh, where: str) -> tuple[float, str]:
    """The factor from file units to metres, and how it was set."""
    require("size_m" not in raw, f"{where}.size_m: ambiguous, not a key: give units (the file's unit), "
            "span_m (largest distance between two points) or diameter_m (volume-equivalent diameter)")
    given = [k for k in SIZE_KEYS if k in raw]
    require(len(given) <= 1, f"{where}: give at most one of {list(SIZE_KEYS)}, got {given}")
    if not given:
        return 1.0, "file taken as metres (no units or size given)"
    key, value = given[0], raw[given[0]]
    if key == "units":
        if value in LENGTH_UNITS:
            return LENGTH_UNITS[value], f"file in {value}"
        require(isinstance(value, str) and _LENGTH.fullmatch(value) is not None,
                f"{where}.units: must be one of {list(LENGTH_UNITS)} or the length of one file unit ('0.17 m' for a "
                f"print at 1:170 in mm), got {value!r}")
        return parse_length(value, f"{where}.units"), f"one file unit is {value}"
    length = parse_length(value, f"{where}.{key}")
    if key == "span_m":
        return length / span(mesh.vertices), f"span set to {length:.4g} m"
    require(mesh.is_watertight and mesh.volume > 0,
            f"{where}.diameter_m: needs a closed mesh (this one is open); give span_m or units instead")
    return length / float(np.cbrt(6.0 * mesh.volume / np.pi)), f"volume-equivalent diameter set to {length:.4g} m"


def _region_mask(region, centres: np.ndarray, where: str) -> np.ndarray:
    """The faces (by centre [F, 3], metres about the centre of mass) that one ``regions`` entry selects."""
    require(isinstance(region, dict) and "material" in region and len(set(region) & set(REGION_SELECTORS)) == 1
            and set(region) <= {"material", *REGION_SELECTORS},
            f"{where}: must be a mapping with material and one of {list(REGION_SELECTORS)}, got {region!r}")
    if "beyond_m" in region:
        return np.linalg.norm(centres, axis=1) > parse_length(region["beyond_m"], f"{where}.beyond_m")
    try:
        box = np.asarray(region["box_m"], dtype=float)
    except (TypeError, ValueError):
        box = np.zeros(0)
    require(box.shape == (2, 3) and np.isfinite(box).all() and (box[0] < box[1]).all(),
            f"{where}.box_m: must be [[x0, y0, z0], [x1, y1, z1]] in metres with x0 < x1, y0 < y1, z0 < z1")
    return ((centres >= box[0]) & (centres <= box[1])).all(axis=1)


def _apply_regions(regions, mesh: trimesh.Trimesh, face_material: np.ndarray, names: tuple[str, ...],
                   where: str) -> tuple[np.ndarray, tuple[str, ...], str]:
    """Face materials after the ``regions`` entries (in order; later ones win), the names still used, and a note."""
    if regions is None:
        return face_material, names, ""
    require(isinstance(regions, list) and regions, f"{where}.regions: must be a non-empty list")
    per_face = np.asarray(names, dtype=object)[face_material]
    notes = []
    for i, region in enumerate(regions):
        mask = _region_mask(region, mesh.triangles_center, f"{where}.regions[{i}]")
        per_face[mask] = check_material(region["material"], f"{where}.regions[{i}].material")
        notes.append(f"{region['material']} on {int(mask.sum())} faces")
        if not mask.any():
            log.warning("%s.regions[%d]: selects no face; check its size against the object's (metres)", where, i)
    used = tuple(dict.fromkeys(per_face.tolist()))
    return (np.array([used.index(m) for m in per_face], dtype=np.int32), used,
            "; regions: " + ", ".join(notes))


def _centre_of_mass(mesh: trimesh.Trimesh) -> np.ndarray:
    if mesh.is_watertight and mesh.volume > 0:
        return np.asarray(mesh.center_mass)
    return (mesh.triangles_center * mesh.area_faces[:, None]).sum(0) / mesh.area_faces.sum()


def _check_span(extent_m: float, kind: str, where: str) -> None:
    """An error for a span the renderer's single-precision arithmetic cannot hold; a warning for an implausible one."""
    require(RENDERABLE_SPAN_M[0] <= extent_m <= RENDERABLE_SPAN_M[1],
            f"{where}: a span of {extent_m:.3g} m is outside what the renderer holds in single precision "
            f"({RENDERABLE_SPAN_M[0]:g} m to {RENDERABLE_SPAN_M[1]:g} m); set units, span_m or diameter_m")
    low, high = PLAUSIBLE_SPAN_M[kind]
    if not low <= extent_m <= high:
        article = "an" if kind[0] in "aeiou" else "a"
        log.warning("%s: a span of %.3g m is implausible for %s %s (expected %g m to %g m); "
                    "set units, span_m or diameter_m", where, extent_m, article, kind, low, high)


def load_user_mesh(raw: dict, kind: str, where: str, base: Path) -> UserMesh:
    """The entry's mesh (module docstring) in metres, centred, oriented, with its materials.

    ``raw`` is the YAML entry, ``where`` names it in errors (``objects[3] (dawn)``) and
    ``base`` is the folder relative mesh paths start from. Each (entry, files) pair is read
    once per process; the result is a copy the caller may change.
    """
    files = [raw.get("mesh")] + [p.get("mesh") for p in raw.get("parts", []) or [] if isinstance(p, dict)]
    stamps = tuple((str(p), p.stat().st_mtime_ns) if p.is_file() else (str(p), 0)
                   for p in ((base / str(f)).resolve() for f in files if f is not None))
    cached = _load_cached(json.dumps(raw, sort_keys=True, default=str), kind, where, str(base), stamps)
    return UserMesh(cached.mesh.copy(), cached.face_material.copy(), cached.material_names, cached.two_sided,
                    cached.summary)


@functools.lru_cache(maxsize=64)
def _load_cached(raw_json: str, kind: str, where: str, base: str, stamps: tuple) -> UserMesh:
    raw = json.loads(raw_json)
    cleaned = [(*_clean(m, where), material) for m, material in _parts(raw, kind, where, Path(base))]
    names = tuple(dict.fromkeys(material for _, _, material in cleaned))
    mesh = trimesh.util.concatenate([m for m, _, _ in cleaned])
    face_material = np.concatenate([np.full(len(m.faces), names.index(mat), np.int32) for m, _, mat in cleaned])
    two_sided, orientation = _orient(mesh)
    factor, how = _scale(raw, mesh, where)
    mesh.apply_scale(factor)
    mesh.apply_translation(-_centre_of_mass(mesh))
    face_material, names, painted = _apply_regions(raw.get("regions"), mesh, face_material, names, where)
    extent = span(mesh.vertices)
    _check_span(extent, kind, where)
    dropped = sum(d for _, d, _ in cleaned)
    summary = (f"{where}: {len(mesh.vertices)} vertices, {len(mesh.faces)} faces in {len(cleaned)} part(s), "
               f"span {extent:.4g} m ({how}); {orientation}" + (f"; {dropped} degenerate or repeated faces dropped"
                                                               if dropped else "") + painted)
    log.info(summary)
    return UserMesh(mesh, face_material, names, two_sided, summary)
