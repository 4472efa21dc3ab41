"""Catalog objects: the 14 built-in models and user catalogs read from YAML.

A :class:`CatalogObject` holds a ``trimesh.Trimesh`` in metres whose origin is the centre
of mass (the point whose projection the manifest stores as ``center_u, center_v``), a
per-face material index and the material names it indexes.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh
import yaml

from prlearn.catalog.asteroids import ASTEROIDS
from prlearn.catalog.descriptor import d2_descriptor
from prlearn.catalog.novel import NOVEL_ASTEROIDS, NOVEL_SATELLITES
from prlearn.catalog.outliers import OUTLIER_NAMES, outlier_object
from prlearn.catalog.parts import assemble
from prlearn.catalog.satellites import SATELLITES
from prlearn.catalog.user_mesh import ENTRY_KEYS, UserMesh, load_user_mesh
from prlearn.errors import PrlearnError, first_line, require
from prlearn.files import check_name

KINDS = ("satellite", "asteroid")
#: Seed of the built-in asteroids' noise and craters; changing it changes the catalog.
CATALOG_SEED = 20190528


@dataclass(frozen=True, eq=False)
class CatalogObject:
    """One recognisable object: identity, mesh (metres, origin at the centre of mass) and materials."""

    name: str
    kind: str
    label: int
    mesh: trimesh.Trimesh
    face_material: np.ndarray = field(repr=False)
    material_names: tuple[str, ...] = ()
    #: Render both sides of every face: an open surface, whose outside is not known (user meshes).
    two_sided: bool = False

    @functools.cached_property
    def bounding_radius_m(self) -> float:
        """Radius of the origin-centred sphere enclosing every vertex; sets the apparent extent.

        Computed once per object (the renderer asks for it per view; the mesh is not edited in place).
        """
        return float(np.linalg.norm(self.mesh.vertices, axis=1).max())

    def submeshes(self) -> dict[str, trimesh.Trimesh]:
        """One mesh per material name (faces re-indexed), for the renderer."""
        out = {}
        for i, name in enumerate(self.material_names):
            faces = self.mesh.faces[self.face_material == i]
            used, inverse = np.unique(faces, return_inverse=True)
            out[name] = trimesh.Trimesh(self.mesh.vertices[used], inverse.reshape(-1, 3), process=False)
        return out

    def fingerprint(self) -> str:
        """16 hex digits of SHA-256 over kind, materials, faces and vertices rounded to 1 um.

        A dataset's lock stores it per object, so renders of a mesh that has since changed
        (a generator, seed or user mesh edited) are never reused as if they were current;
        rounding makes last-bit float differences between library versions change it only for
        a vertex coordinate that sits on a rounding boundary.
        """
        sides = "|two_sided" if self.two_sided else ""  # absent for one-sided objects: built-ins keep their prints
        digest = hashlib.sha256(f"{self.kind}|{'|'.join(self.material_names)}{sides}".encode())
        for array in (np.rint(np.asarray(self.mesh.vertices) * 1e6).astype(np.int64),
                      np.asarray(self.mesh.faces, dtype=np.int64), np.asarray(self.face_material, dtype=np.int64)):
            digest.update(np.ascontiguousarray(array).tobytes())
        return digest.hexdigest()[:16]


def _object_seed(name: str) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([CATALOG_SEED, zlib.crc32(name.encode())]))


_SATELLITE_BUILDERS = {**SATELLITES, **NOVEL_SATELLITES}
_ASTEROID_BUILDERS = {**ASTEROIDS, **NOVEL_ASTEROIDS}


def _builtin(name: str) -> tuple[str, trimesh.Trimesh, np.ndarray, tuple[str, ...]]:
    if name.startswith("outlier_"):
        return outlier_object(name, _object_seed(name), _reference_descriptors())
    if name in _SATELLITE_BUILDERS:
        mesh, face_material, names = assemble(_SATELLITE_BUILDERS[name]())
        return "satellite", mesh, face_material, names
    mesh = _ASTEROID_BUILDERS[name](_object_seed(name))
    mesh.apply_translation(-mesh.center_mass)
    return "asteroid", mesh, np.zeros(len(mesh.faces), dtype=np.int32), ("regolith",)


BUILTIN_NAMES = tuple(SATELLITES) + tuple(ASTEROIDS)
#: The held-out objects of ``prlearn.catalog.novel`` (``catalog.path: novel``), never in training.
NOVEL_NAMES = tuple(NOVEL_SATELLITES) + tuple(NOVEL_ASTEROIDS)
#: Named sets ``catalog.path`` may give instead of a YAML file.
NAMED_CATALOGS = {"novel": NOVEL_NAMES, "outliers": OUTLIER_NAMES}


@functools.cache
def _builtin_cached(name: str):
    return _builtin(name)


@functools.cache
def _reference_descriptors() -> np.ndarray:
    """D2 signatures of the catalog and held-out objects, which outlier objects must keep away from."""
    return np.stack([d2_descriptor(_builtin_cached(n)[1]) for n in BUILTIN_NAMES + NOVEL_NAMES])


def builtin_objects(names: tuple[str, ...] = BUILTIN_NAMES) -> list[CatalogObject]:
    """The 14 built-in objects, labels 0-6 the satellites and 7-13 the asteroids (order of BUILTIN_NAMES)."""
    objects = []
    for label, name in enumerate(names):
        kind, mesh, face_material, names = _builtin_cached(name)
        objects.append(CatalogObject(name, kind, label, mesh.copy(), face_material.copy(), names))
    return objects


def _user_object(raw: dict, index: int, base: Path) -> tuple[str, str, UserMesh]:
    entry = f"objects[{index}]"
    require(isinstance(raw, dict), f"{entry}: must be a mapping with name, kind and mesh")
    for key in ("name", "kind"):
        require(key in raw, f"{entry}.{key}: missing")
    require("mesh" in raw or "parts" in raw, f"{entry}.mesh: missing (or parts: a file per part)")
    unknown = sorted(set(raw) - {"name", "kind", "size_m", *ENTRY_KEYS})
    require(not unknown, f"{entry}: unknown keys {unknown}; known: {['name', 'kind', *ENTRY_KEYS]}")
    name, kind = check_name(raw["name"], f"{entry}.name", "object name"), str(raw["kind"])
    entry = f"objects[{index}] ({name})"
    require(kind in KINDS, f"{entry}.kind: must be one of {KINDS}, got {kind!r}")
    return name, kind, load_user_mesh(raw, kind, entry, base)


#: The top-level keys of a catalog YAML.
CATALOG_KEYS = ("objects", "include_builtin")


def _read_yaml(path: Path) -> dict:
    require(path.is_file(), f"catalog.path: file not found: {path}")
    try:
        doc = yaml.safe_load(path.read_bytes().decode("utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise PrlearnError(f"catalog.path: invalid YAML (UTF-8) in {path}: {first_line(exc)}") from None
    require(isinstance(doc, dict) and isinstance(doc.get("objects"), list) and doc["objects"],
            f"catalog.path: {path} needs a non-empty top-level 'objects:' list")
    unknown = sorted(set(doc) - set(CATALOG_KEYS))
    require(not unknown, f"catalog.path: unknown top-level key(s) {unknown} in {path}; known: {list(CATALOG_KEYS)}")
    require(isinstance(doc.get("include_builtin", True), bool),
            f"catalog.path: include_builtin must be true or false in {path}, got {doc.get('include_builtin')!r}")
    return doc


def load_catalog(path: str | Path | None = None) -> list[CatalogObject]:
    """The object catalog: the 14 built-ins (``None``), the held-out novelty objects (``"novel"``,
    labelled in NOVEL_NAMES order), the random outlier-exposure objects (``"outliers"``,
    :mod:`prlearn.catalog.outliers`), or those of a user catalog YAML.

    A YAML has a top-level ``objects:`` list of entries with ``name``, ``kind``
    (satellite/asteroid) and the mesh keys of :mod:`prlearn.catalog.user_mesh`: ``mesh``
    (relative to the YAML) or ``parts``, one size (``units``, ``span_m`` or ``diameter_m``)
    and ``material`` (a name, or one per part). ``include_builtin: true`` (the default)
    keeps the built-ins: an entry with a built-in's name replaces it, others are appended.
    Labels are positions in the resulting list.
    """
    if path is None:
        return builtin_objects()
    if str(path) in NAMED_CATALOGS:
        return builtin_objects(NAMED_CATALOGS[str(path)])
    path = Path(path)
    doc = _read_yaml(path)
    objects = builtin_objects() if doc.get("include_builtin", True) else []
    names = [o.name for o in objects]
    seen = set()
    for i, raw in enumerate(doc["objects"]):
        name, kind, user = _user_object(raw, i, path.parent)
        require(name not in seen, f"objects[{i}].name: duplicate name {name!r} in {path}")
        seen.add(name)
        obj = CatalogObject(name, kind, 0, user.mesh, user.face_material, user.material_names, user.two_sided)
        if name in names:
            objects[names.index(name)] = obj
        else:
            objects.append(obj)
            names.append(name)
    return [dataclasses.replace(o, label=i) for i, o in enumerate(objects)]


def select_objects(catalog: list[CatalogObject], names: list[str] | None,
                   field: str = "dataset.objects") -> list[CatalogObject]:
    """The catalog objects named in ``names`` (all when None or empty); unknown names are an error naming ``field``."""
    if not names:
        return catalog
    known = {o.name: o for o in catalog}
    unknown = [n for n in names if n not in known]
    require(not unknown, f"{field}: unknown object(s) {unknown}; known: {sorted(known)}")
    return [known[n] for n in names]
