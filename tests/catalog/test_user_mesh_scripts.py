"""One catalog entry for every script that takes a mesh: silhouettes, repeatability, graphs and the pose target.

The user's files have the pitfalls of real ones: a radar-style rock in km with inward normals and its origin at a
corner of its box, and a probe as OBJ groups (bus and solar array) at print scale.
"""

import csv
import json

import numpy as np
import pytest
import trimesh

from prlearn.errors import PrlearnError
from prlearn.tasks.graph_recognition import run_graph_recognition
from prlearn.tasks.pose import run_pose
from prlearn.tasks.repeatability import run_repeatability_study
from prlearn.tasks.sfs import run_sfs_study
from tests.composed import composed


def _probe_obj(path) -> None:
    """A 1 x 1 x 1 bus (group ``bus``) with a 3 x 1 array (group ``array``) on each side, in millimetres of a print."""
    lines, offset = [], 0
    shift = trimesh.transformations.translation_matrix
    for group, box in (("bus", trimesh.creation.box([10, 10, 10])),
                       ("array", trimesh.creation.box([30, 10, 0.5], shift([20, 0, 0]))),
                       ("array", trimesh.creation.box([30, 10, 0.5], shift([-20, 0, 0])))):
        lines += [f"v {x} {y} {z}" for x, y, z in box.vertices + 40.0] + [f"g {group}"]
        lines += [f"f {a + offset + 1} {b + offset + 1} {c + offset + 1}" for a, b, c in box.faces]
        offset += len(box.vertices)
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def user_catalog(tmp_path_factory):
    folder = tmp_path_factory.mktemp("user")
    rock = trimesh.creation.icosphere(subdivisions=4)
    rock.vertices *= 1.0 + 0.15 * np.sin(3 * rock.vertices[:, [0]]) * np.cos(2 * rock.vertices[:, [1]])
    rock.apply_scale([0.25, 0.15, 0.1])
    rock.apply_translation(-rock.bounds[0])  # origin at a corner of the box
    rock.invert()
    rock.export(folder / "rock.obj")
    _probe_obj(folder / "probe.obj")
    path = folder / "catalog.yaml"
    path.write_text("include_builtin: false\nobjects:\n"
                    "  - {name: rock, kind: asteroid, mesh: rock.obj, units: km}\n"
                    "  - {name: probe, kind: satellite, mesh: probe.obj, span_m: 7 m,"
                    " material: {array: solar_cell, default: mli_foil}}\n")
    return path


def test_silhouette_carving_of_a_user_mesh(user_catalog, tmp_path):
    cfg = composed("sfs", f"catalog.path={user_catalog}", "sfs.objects=[rock]", "sfs.views=[3,12]", "sfs.extent_px=[24]",
                   "sfs.spp=4", "sfs.iou_resolution=40", "sfs.radial_steps=48", "sfs.sphere_subdivisions=3",
                   "sfs.methods=[sphere]", "progress=false")
    run_sfs_study(cfg, tmp_path)
    rows = {int(r["views"]): float(r["iou"]) for r in csv.DictReader((tmp_path / "results.csv").open())}
    assert rows[12] > 0.8 and rows[12] > rows[3]  # carved about the centre of mass, outward normals


def test_repeatability_study_on_a_user_mesh(user_catalog, tmp_path):
    cfg = composed("repeatability", f"catalog.path={user_catalog}", "study.meshes=[rock]",
                   "study.operators=[cotangent]", "study.levels=[0.2]", "study.vertex_levels=[0.05]", "study.trials=1",
                   "study.max_edge_fraction=0.12", "picture.mesh=rock", "picture.operator=cotangent",
                   "picture.size_px=64", "picture.spp=2", "progress=false")
    report = run_repeatability_study(cfg, tmp_path)
    assert report["picture"]["mesh"] == "rock" and report["picture"]["keypoints"] > 0
    assert {m for m, _ in report["meshes"]} == {"rock"}


def test_graph_recognition_of_user_meshes(user_catalog, tmp_path):
    cfg = composed("graph_recognition", f"catalog.path={user_catalog}", "graph_recognition.objects=[rock,probe]",
                   "graph_recognition.trials=1", "graph_recognition.remesh_resolutions=[]",
                   "graph_recognition.vertex_levels=[0.01]",
                   "graph_recognition.sfs_extents_px=[]", "graph_recognition.novel=false", "progress=false")
    run_graph_recognition(cfg, tmp_path)
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    rigid = {r["object"]: r["predicted"] for r in rows if r["case"] == "rigid"}
    assert rigid == {"rock": "rock", "probe": "probe"}


def test_a_user_mesh_as_the_pose_target(user_catalog, tmp_path):
    cfg = composed("pose", f"catalog.path={user_catalog}", "target.object=probe", "tests=[approach]",
                   "models=[harris3d]", "camera.render_width=256", "scenario.duration_s=2", "scenario.frame_rate_hz=1",
                   "tracker.gate_px=6", "render.spp=2", "progress=false")
    run_pose(cfg, tmp_path)
    rows = list(csv.DictReader((tmp_path / "summary.csv").open()))
    assert {r["model"] for r in rows} == {"harris3d"} and int(rows[0]["frames"]) == 3
    model = list(csv.DictReader((tmp_path / "model_harris3d.csv").open()))
    assert len(model) >= 4  # the radius follows the probe's size, not the seed's 35 mm
    with pytest.raises(PrlearnError, match=r"scenario: the approach comes to 2 m of probe's centre, inside its "
                                           r"bounding sphere \(3.\d+ m\)"):  # ranges set for a 1 m target
        run_pose(composed("pose", f"catalog.path={user_catalog}", "target.object=probe", "tests=[approach]",
                          "scenario.end_range_m=2.0"), tmp_path)
    with pytest.raises(PrlearnError, match="catalog.path: .* target.object is null"):
        run_pose(composed("pose", f"catalog.path={user_catalog}"), tmp_path)
    with pytest.raises(PrlearnError, match=r"target.object: unknown object\(s\) \['rover'\]"):
        run_pose(composed("pose", f"catalog.path={user_catalog}", "target.object=rover"), tmp_path)


def test_each_loaded_object_is_summarised_once(user_catalog, caplog):
    import logging

    from prlearn.catalog import load_catalog
    from prlearn.catalog.user_mesh import _load_cached

    _load_cached.cache_clear()
    with caplog.at_level(logging.INFO, logger="prlearn.catalog.user_mesh"):
        load_catalog(user_catalog)
        load_catalog(user_catalog)
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 2, lines
    assert "objects[0] (rock)" in lines[0] and "inward-facing faces turned outward" in lines[0]
    assert "objects[1] (probe)" in lines[1] and "2 part(s)" in lines[1] and "span 7 m" in lines[1]
    json.dumps(lines)  # plain strings: they go to Hydra's job log


def test_mesh_report_says_what_each_object_became(user_catalog, tmp_path):
    from prlearn.tasks.meshes import run_mesh_report

    report = run_mesh_report(composed("meshes", f"catalog.path={user_catalog}", "progress=false"), tmp_path)
    rows = {r["object"]: r for r in report["objects"]}
    assert rows["rock"]["span_m"] == pytest.approx(500.0, rel=0.1) and not rows["rock"]["two_sided"]
    assert rows["probe"]["span_m"] == pytest.approx(7.0) and set(rows["probe"]["materials"].split()) == {"mli_foil", "solar_cell"}
    assert rows["rock"]["harris3d_keypoints"] > 0 and rows["rock"]["graph_points"] > 0
    assert rows["rock"]["nearest_builtin"] in {"bennu", "ryugu", "itokawa", "eros", "vesta", "gaspra", "steins"}
    assert np.isnan(rows["rock"]["d2_same_name"])  # no built-in is called rock
    assert (tmp_path / "meshes.csv").read_text().startswith("object,kind,vertices")
