"""The dataset writer: manifest geometry, determinism, resume, config lock, shards, bad input."""

from pathlib import Path

import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.files import read_csv, read_png
from prlearn.geometry.phase import phase_angle
from prlearn.geometry.rotations import quat_to_matrix
from prlearn.render import dataset as dataset_module
from prlearn.render import render_dataset
from prlearn.render.dataset import MANIFEST_COLUMNS


def _files(root):
    return {p.relative_to(root): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_manifest_geometry_is_recomputable(tiny_spec):
    spec = tiny_spec()
    report = render_dataset(spec, progress=False)
    assert report.complete and report.rendered == 2 * 2 * 4
    rows = read_csv(spec.path / "manifest.csv")
    assert list(rows[0]) == MANIFEST_COLUMNS and len(rows) == 16
    f = lambda r, *keys: np.array([float(r[k]) for k in keys])  # noqa: E731
    for r in rows:
        pos, sun = f(r, "pos_x", "pos_y", "pos_z"), f(r, "sun_x", "sun_y", "sun_z")
        assert np.degrees(phase_angle(sun, -pos)) == pytest.approx(float(r["phase_deg"]), abs=1e-9)
        lo, hi = spec.bins[int(r["bin"])].range_for_split(r["split"])
        assert lo <= float(r["phase_deg"]) <= hi
        assert spec.extent_px[0] - 1e-6 <= float(r["extent_px"]) <= spec.extent_px[1] + 1e-6
        u, v = spec.camera.project(pos)
        assert (u, v) == pytest.approx((float(r["center_u"]), float(r["center_v"])))
        assert np.linalg.norm(f(r, "sun_u", "sun_v")) == pytest.approx(1.0)
        r_cam_obj = quat_to_matrix(f(r, "q_w", "q_x", "q_y", "q_z"))
        np.testing.assert_allclose(r_cam_obj @ r_cam_obj.T, np.eye(3), atol=1e-12)
        for folder in ("clean", "mask", "crisp", "blurry"):
            image = read_png(spec.path / folder / r["file"])
            assert image.shape == (24, 24) and image.dtype == (np.uint8 if folder == "mask" else np.uint16)
    assert (spec.path / "contact_sheet.png").exists() is False  # the script draws it, not the library
    splits = [r["split"] for r in rows if r["object"] == "bennu" and r["bin"] == "0"]
    assert splits == ["train", "train", "val", "test"]


def test_same_config_and_seed_give_identical_bytes(tiny_spec, tmp_path):
    a = tiny_spec(root=tmp_path / "a")
    b = tiny_spec(root=tmp_path / "b", batch_size=3)  # a different chunking must not matter
    render_dataset(a, progress=False)
    render_dataset(b, progress=False)
    fa, fb = _files(a.path), _files(b.path)
    images = [k for k in fa if k.suffix == ".png"]
    assert images and all(fa[k] == fb[k] for k in images)
    assert fa[Path("manifest.csv")] == fb[Path("manifest.csv")]
    c = tiny_spec(root=tmp_path / "c", seed=1)
    render_dataset(c, progress=False)
    assert _files(c.path)[images[0]] != fa[images[0]]


def test_interrupted_job_resumes_without_duplicates(tiny_spec, monkeypatch, tmp_path):
    spec = tiny_spec()
    calls = {"n": 0}
    original = dataset_module.write_csv

    def crash_on_third_chunk(path, rows, columns, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt  # as if the job were killed between chunks
        original(path, rows, columns, *args, **kwargs)

    monkeypatch.setattr(dataset_module, "write_csv", crash_on_third_chunk)
    with pytest.raises(KeyboardInterrupt):
        render_dataset(spec, progress=False)
    assert not (spec.path / "manifest.csv").exists()
    monkeypatch.setattr(dataset_module, "write_csv", original)
    report = render_dataset(spec, progress=False)
    # Chunks of 5, 3, 5, 3: the first two were done; the crashed third is redone (the fourth may
    # have been written by the background writer before the crash surfaced).
    assert report.complete and report.skipped >= 8 and report.rendered >= 5
    assert report.skipped + report.rendered == 16
    rows = read_csv(spec.path / "manifest.csv")
    assert len({r["file"] for r in rows}) == len(rows) == 16
    fresh = tiny_spec(root=tmp_path / "fresh")
    render_dataset(fresh, progress=False)
    assert _files(spec.path).keys() == _files(fresh.path).keys()
    assert all(_files(spec.path)[k] == v for k, v in _files(fresh.path).items() if k.suffix in (".png", ".csv"))


def test_a_finished_dataset_is_not_merged_again(tiny_spec):
    """Asking again for a complete dataset renders nothing and leaves its manifest as it was; a lost manifest
    is merged again from the parts."""
    spec = tiny_spec()
    render_dataset(spec, progress=False)
    manifest = spec.path / "manifest.csv"
    before = (manifest.stat().st_mtime_ns, manifest.read_bytes())
    report = render_dataset(spec, progress=False)
    assert report.complete and report.rendered == 0 and report.skipped == 16
    assert (manifest.stat().st_mtime_ns, manifest.read_bytes()) == before
    manifest.unlink()
    assert render_dataset(spec, progress=False).complete and manifest.read_bytes() == before[1]


def test_refuses_to_mix_configs_unless_overwrite(tiny_spec):
    render_dataset(tiny_spec(), progress=False)
    with pytest.raises(PrlearnError, match="different config .*differs in: spp"):
        render_dataset(tiny_spec(spp=8), progress=False)
    report = render_dataset(tiny_spec(spp=8), overwrite=True, progress=False)
    assert report.complete and report.rendered == 16


def test_refuses_renders_of_a_mesh_that_has_changed_since(tiny_spec, tmp_path):
    """The lock holds each object's mesh fingerprint: editing a catalog file never reuses old renders."""
    import trimesh
    trimesh.creation.icosphere(subdivisions=2).export(tmp_path / "rock.stl")
    catalog = tmp_path / "catalog.yaml"
    write = lambda size: catalog.write_text(  # noqa: E731
        f"include_builtin: false\nobjects:\n  - {{name: rock, kind: asteroid, mesh: rock.stl, span_m: {size}}}\n")
    write(500)
    spec = tiny_spec(objects=(), catalog_path=str(catalog), images_per_object_per_bin=1, split_fractions=(1, 0, 0))
    render_dataset(spec, progress=False)
    assert render_dataset(spec, progress=False).rendered == 0  # unchanged mesh: reused
    write(800)
    again = r"differs in: catalog meshes of rock\); render it again \(overwrite=true in scripts/render.py"
    with pytest.raises(PrlearnError, match=again):
        render_dataset(spec, progress=False)


def test_shards_render_disjoint_parts_and_merge(tiny_spec, tmp_path):
    spec = tiny_spec()
    first = render_dataset(spec, shard=0, num_shards=2, progress=False)
    assert not first.complete and not (spec.path / "manifest.csv").exists()
    second = render_dataset(spec, shard=1, num_shards=2, progress=False)
    assert second.complete and first.rendered + second.rendered == 16
    whole = tiny_spec(root=tmp_path / "whole")
    render_dataset(whole, progress=False)
    assert (spec.path / "manifest.csv").read_bytes() == (whole.path / "manifest.csv").read_bytes()


@pytest.mark.parametrize("overrides, message", [
    ({"images_per_object_per_bin": 0}, "images_per_object_per_bin: must be >= 1"),
    ({"extent_px": (20.0, 10.0)}, "extent_px: need 0 < min <= max"),
    ({"split_fractions": (0.5, 0.5, 0.5)}, "sum to 1"),
    ({"bins": ()}, "at least one phase-angle bin"),
])
def test_bad_specs_fail_before_rendering(tiny_spec, overrides, message):
    with pytest.raises(PrlearnError, match=message):
        tiny_spec(**overrides)


def test_unknown_object_fails_before_anything_is_written(tiny_spec):
    spec = tiny_spec(objects=("bennu", "deathstar"))
    with pytest.raises(PrlearnError, match="deathstar"):
        render_dataset(spec, progress=False)
    assert not spec.path.exists()


@pytest.mark.parametrize("overwrite", [False, True])
def test_a_foreign_folder_is_neither_written_nor_deleted(tiny_spec, overwrite):
    spec = tiny_spec()
    spec.path.mkdir(parents=True)
    (spec.path / "thesis.tex").write_text("years of work")
    with pytest.raises(PrlearnError, match="exists and is not a prlearn dataset"):
        render_dataset(spec, overwrite=overwrite, progress=False)
    assert sorted(p.name for p in spec.path.iterdir()) == ["thesis.tex"]


def test_views_without_a_lit_surface_are_drawn_again_and_still_re_render_alone(tiny_spec):
    """Dawn at 104-138 deg phase: some views see only its shadowed side; none may stay a pure-noise image."""
    from prlearn.geometry.phase import PhaseBin
    from prlearn.render.dataset import image_seed
    from prlearn.render.store import StoredDataset

    spec = tiny_spec(name="lit", objects=("dawn",), images_per_object_per_bin=30, split_fractions=(1.0, 0.0, 0.0),
                     bins=(PhaseBin(0, (104.0, 138.0), (108.0, 134.0)),))
    report = render_dataset(spec, progress=False)
    manifest = StoredDataset.open(spec.path).manifest
    assert report.redrawn > 0 and (manifest["radiance_peak"] > 0).all()
    redrawn = [i for i in range(30) if int(manifest["seed"][i]) != image_seed(spec.seed, "dawn", 0, "train", i)]
    assert 0 < len(redrawn) <= report.redrawn  # a view may be drawn again more than once
    from prlearn.catalog import load_catalog, select_objects
    from prlearn.render.views import ViewSampling, sample_views

    dawn = select_objects(load_catalog(), ["dawn"])[0]
    i = redrawn[0]  # its geometry is the one its recorded seed draws
    view = sample_views([int(manifest["seed"][i])], [ViewSampling((104.0, 138.0), spec.extent_px, spec.max_offset_px)],
                        spec.camera, dawn.bounding_radius_m)
    assert np.allclose(view.pos_cam[0], [manifest[f"pos_{a}"][i] for a in "xyz"])
    again = render_dataset(spec, progress=False)  # the finished dataset is kept as it is
    assert again.rendered == 0 and again.skipped == 30
