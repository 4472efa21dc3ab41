"""What ``scripts/meshes.py`` writes: a report on each object of a catalog (``meshes.csv``, ``report.json``).

Per object: vertices, faces, span and bounding radius (metres), whether it renders two-sided;
Harris3D keypoints at the object-relative default radius (``prlearn.keypoints.harris``) and
the keypoint graph's size (``prlearn.keypoints.graphs``); and the D2 shape distance
(``prlearn.catalog.descriptor``) to the nearest built-in object and to the built-in of the
same name, if there is one.
"""

from __future__ import annotations

import time
from pathlib import Path

from tqdm import tqdm

from prlearn.catalog import CatalogObject, load_catalog, select_objects
from prlearn.catalog.user_mesh import span
from prlearn.errors import PrlearnError
from prlearn.files import write_csv, write_json
from prlearn.keypoints.graphs import graph_from_mesh
from prlearn.keypoints.harris import harris3d, harris_radius
from prlearn.schema import check_types
from prlearn.shape.identify import ShapeCatalog

COLUMNS = ["object", "kind", "vertices", "faces", "span_m", "bounding_radius_m", "two_sided", "materials",
           "harris3d_radius_m", "harris3d_keypoints", "graph_points", "keypoints_s", "nearest_builtin", "d2_nearest",
           "d2_same_name"]


def _keypoints(obj: CatalogObject) -> dict:
    """Harris3D and graph keypoints at the defaults; a failure is recorded as its one-line message."""
    v, f = obj.mesh.vertices, obj.mesh.faces
    start = time.perf_counter()
    try:
        radius = harris_radius(v, f)
        row = {"harris3d_radius_m": radius, "harris3d_keypoints": len(harris3d(v, f, radius))}
    except PrlearnError as exc:
        row = {"harris3d_radius_m": float("nan"), "harris3d_keypoints": f"error: {exc}"}
    try:
        row["graph_points"] = len(graph_from_mesh(obj.name, v, f).positions)
    except PrlearnError as exc:
        row["graph_points"] = f"error: {exc}"
    return {**row, "keypoints_s": time.perf_counter() - start}


def mesh_rows(objects: list[CatalogObject], keypoints: bool = True, progress: bool = True) -> list[dict]:
    """One report row (``COLUMNS``) per object."""
    builtins = load_catalog()
    reference = ShapeCatalog([o.name for o in builtins], [o.mesh for o in builtins])
    rows = []
    for obj in tqdm(objects, desc="meshes", disable=not progress):
        distances = reference.distances(obj.mesh)
        same = [d for name, d in zip(reference.names, distances) if name == obj.name]
        rows.append({"object": obj.name, "kind": obj.kind, "vertices": len(obj.mesh.vertices),
                     "faces": len(obj.mesh.faces), "span_m": span(obj.mesh.vertices),
                     "bounding_radius_m": obj.bounding_radius_m, "two_sided": obj.two_sided,
                     "materials": " ".join(obj.material_names),
                     **(_keypoints(obj) if keypoints else {}),
                     "nearest_builtin": reference.names[int(distances.argmin())], "d2_nearest": float(distances.min()),
                     "d2_same_name": float(same[0]) if same else float("nan")})
    return rows


def run_mesh_report(cfg: dict, out: Path) -> dict:
    """``scripts/meshes.py``: the report rows of the catalog's (selected) objects into ``out``."""
    check_types(cfg, {"objects": list[str], "keypoints": bool, "progress": bool})
    objects = select_objects(load_catalog(cfg["catalog"]["path"]), list(cfg["objects"]), "objects")
    rows = mesh_rows(objects, cfg["keypoints"], cfg["progress"])
    write_csv(out / "meshes.csv", rows, [c for c in COLUMNS if c in rows[0]])
    report = {"catalog": cfg["catalog"]["path"], "objects": rows}
    write_json(out / "report.json", report)
    return report
