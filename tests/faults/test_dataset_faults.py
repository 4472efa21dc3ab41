"""Faults against the dataset writer: unsafe names, resumes with another batch size, deleted or emptied files,
concurrent shards, late-failing catalogs. Each case asserts the promise: a one-line error naming the field or
file before anything is written, or a dataset byte-identical to an uninterrupted render."""

from __future__ import annotations

from pathlib import Path

import pytest
import trimesh
import yaml

from prlearn.catalog import load_catalog
from prlearn.errors import PrlearnError
from prlearn.files import TMP_SUFFIX, read_csv
from prlearn.render import dataset as dataset_module
from prlearn.render import render_dataset
from prlearn.render.sensor import SensorModel


def _files(root: Path) -> dict[Path, bytes]:
    return {p.relative_to(root): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _images_and_manifest(root: Path) -> dict[Path, bytes]:
    return {k: v for k, v in _files(root).items() if k.suffix == ".png" or k.name == "manifest.csv"}


@pytest.fixture
def reference(tiny_spec, tmp_path):
    """The tiny dataset rendered once, uninterrupted, with the default chunking of the fixture (5)."""
    spec = tiny_spec(root=tmp_path / "reference")
    render_dataset(spec, progress=False)
    return _images_and_manifest(spec.path)


def _catalog(tmp_path: Path, **entry) -> Path:
    mesh = tmp_path / "rock.ply"
    trimesh.creation.icosphere(subdivisions=2).export(mesh)
    path = tmp_path / "catalog.yaml"
    path.write_text(yaml.safe_dump({"objects": [{"name": "rock", "kind": "asteroid", "mesh": mesh.name, **entry}]}))
    return path


BAD_NAMES = ["", "/etc/evil", "../escape", "a/b", ".", "..", ".hidden", "x" * 65, "tab\tname", "new\nline",
             "sp ace", "star*", "caf\u00e9", "-leading", 7, None, True, ["list"]]


@pytest.mark.parametrize("name", BAD_NAMES, ids=repr)
def test_an_unsafe_object_name_is_refused_before_anything_is_written(tmp_path, name):
    path = _catalog(tmp_path, name=name)
    with pytest.raises(PrlearnError, match=r"^objects\[0\]\.name: .* is not a usable object name"):
        load_catalog(path)


@pytest.mark.parametrize("name", [n for n in BAD_NAMES if isinstance(n, str)], ids=repr)
def test_an_unsafe_dataset_or_sensor_name_is_refused(tiny_spec, name):
    with pytest.raises(PrlearnError, match=r"^dataset\.name: "):
        tiny_spec(name=name)
    with pytest.raises(PrlearnError, match=r"^sensor .*\.name: .* is not a usable sensor name"):
        tiny_spec(sensors=(SensorModel(name=name),))


@pytest.mark.parametrize("doc, message", [
    (b"\xff\xfe\x00bad", "invalid YAML"),
    (b"objects: [", "invalid YAML"),
    (b"object:\n  - {name: rock}\n", "non-empty top-level 'objects:'"),
    (b"objects: []\n", "non-empty top-level 'objects:'"),
    (b"objects:\n  - {name: rock, kind: asteroid, mesh: rock.ply}\ninclude_builtins: false\n",
     r"unknown top-level key\(s\) \['include_builtins'\]"),
    (b"objects:\n  - {name: rock, kind: asteroid, mesh: rock.ply}\ninclude_builtin: maybe\n",
     "include_builtin must be true or false"),
])
def test_a_malformed_catalog_file_is_a_one_line_error(tmp_path, doc, message):
    _catalog(tmp_path, name="rock")
    (tmp_path / "catalog.yaml").write_bytes(doc)
    with pytest.raises(PrlearnError, match=message):
        load_catalog(tmp_path / "catalog.yaml")


@pytest.mark.parametrize("size", ["abc", 0, -1.0, float("nan"), float("inf"), True, [1.0]], ids=repr)
def test_a_bad_size_is_a_one_line_error(tmp_path, size):
    with pytest.raises(PrlearnError, match=r"objects\[0\] \(rock\)\.span_m: (must be a positive|a length is)"):
        load_catalog(_catalog(tmp_path, span_m=size))


def test_an_unknown_material_fails_before_the_lock_so_the_corrected_catalog_renders(tiny_spec, tmp_path):
    bad = _catalog(tmp_path, name="rock", material="unobtainium")
    spec = tiny_spec(catalog_path=str(bad), objects=("rock",))
    with pytest.raises(PrlearnError, match="material: unknown 'unobtainium'"):
        render_dataset(spec, progress=False)
    assert not (spec.path / "config.yaml").exists()
    good = _catalog(tmp_path, name="rock", material="regolith")
    assert render_dataset(tiny_spec(catalog_path=str(good), objects=("rock",)), progress=False).complete


@pytest.mark.parametrize("first, second", [(3, 128), (128, 3), (2, 7), (16, 5)])
def test_a_resume_with_another_batch_size_keeps_every_image_once(tiny_spec, reference, first, second):
    spec = tiny_spec(batch_size=first)
    render_dataset(spec, progress=False)
    report = render_dataset(tiny_spec(batch_size=second), progress=False)
    assert report.complete and report.rendered == 0
    assert _images_and_manifest(spec.path) == reference


@pytest.mark.parametrize("first, second", [(3, 128), (128, 3), (4, 6)])
def test_killed_then_resumed_with_another_batch_size_gives_the_uninterrupted_bytes(tiny_spec, reference,
                                                                                   monkeypatch, first, second):
    original, calls = dataset_module.write_csv, {"n": 0}

    def killed_on_second_part(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        original(*args, **kwargs)

    monkeypatch.setattr(dataset_module, "write_csv", killed_on_second_part)
    with pytest.raises(KeyboardInterrupt):
        render_dataset(tiny_spec(batch_size=first), progress=False)
    monkeypatch.setattr(dataset_module, "write_csv", original)
    spec = tiny_spec(batch_size=second)
    assert render_dataset(spec, progress=False).complete
    assert _images_and_manifest(spec.path) == reference
    assert len(read_csv(spec.path / "manifest.csv")) == 16


def test_a_dataset_whose_lock_predates_the_chunk_size_keeps_its_own_chunks(tiny_spec, reference):
    spec = tiny_spec(batch_size=3)
    render_dataset(spec, progress=False)
    lock_path = spec.path / "config.yaml"
    lock = yaml.safe_load(lock_path.read_text())
    del lock["chunk_size"]
    lock_path.write_text(yaml.safe_dump(lock))
    (spec.path / "manifest.csv").unlink()
    assert render_dataset(tiny_spec(batch_size=128), progress=False).complete
    assert yaml.safe_load(lock_path.read_text())["chunk_size"] == 3
    assert _images_and_manifest(spec.path) == reference


@pytest.mark.parametrize("folder", ["clean", "mask", "crisp", "blurry"])
@pytest.mark.parametrize("damage", ["delete", "empty"])
def test_a_deleted_or_emptied_image_is_rendered_again(tiny_spec, reference, folder, damage):
    spec = tiny_spec()
    render_dataset(spec, progress=False)
    victim = spec.path / folder / read_csv(spec.path / "manifest.csv")[7]["file"]
    victim.unlink() if damage == "delete" else victim.write_bytes(b"")
    report = render_dataset(spec, progress=False)
    assert report.complete and report.rendered == 3  # chunks of 5, 3, 5, 3: image 7 is in the second
    assert _images_and_manifest(spec.path) == reference


@pytest.mark.parametrize("lost", ["part", "manifest", "parts folder"])
def test_lost_bookkeeping_is_rebuilt(tiny_spec, reference, lost):
    import shutil

    spec = tiny_spec()
    render_dataset(spec, progress=False)
    target = {"part": spec.path / "parts" / "chunk_000001.csv", "manifest": spec.path / "manifest.csv",
              "parts folder": spec.path / "parts"}[lost]
    shutil.rmtree(target) if target.is_dir() else target.unlink()
    assert render_dataset(spec, progress=False).complete
    assert _images_and_manifest(spec.path) == reference


@pytest.mark.parametrize("content", [b"", b"\x00\xff\x13garbage", b"- just\n- a list\n", b"key: [unclosed"])
def test_a_corrupted_lock_is_a_one_line_error(tiny_spec, content):
    spec = tiny_spec()
    render_dataset(spec, progress=False)
    (spec.path / "config.yaml").write_bytes(content)
    with pytest.raises(PrlearnError, match=r"config\.yaml: (unreadable dataset lock|not a dataset lock)"):
        render_dataset(spec, progress=False)


def test_start_up_clean_up_leaves_another_shards_temporaries_alone(tiny_spec, reference):
    spec = tiny_spec()
    render_dataset(spec, shard=0, num_shards=2, progress=False)
    folder = spec.path / "clean" / "bennu" / "train"
    stale = {k: folder / f".bennu_b0_train_0000{k}.png.shard{k}of2.abcd{TMP_SUFFIX}" for k in (0, 1)}
    for p in stale.values():
        p.write_bytes(b"half-written by a killed or a running shard")
    render_dataset(spec, shard=1, num_shards=2, progress=False)
    assert not stale[1].exists() and stale[0].exists()  # shard 0 may still be writing it
    render_dataset(spec, shard=0, num_shards=2, progress=False)
    assert not stale[0].exists()
    assert _images_and_manifest(spec.path) == reference


def test_nothing_is_written_outside_the_renders_root(tiny_spec, tmp_path):
    spec = tiny_spec()
    render_dataset(spec, progress=False)
    outside = {p for p in tmp_path.rglob("*") if not p.is_relative_to(spec.root)}
    assert outside == set()


@pytest.mark.parametrize("damage", ["delete", "corrupt"])
def test_what_the_reader_tells_the_user_to_do_restores_the_dataset(tiny_spec, reference, damage):
    from prlearn.learn.data import load_bin

    spec = tiny_spec()
    render_dataset(spec, progress=False)
    victim = spec.path / "crisp" / read_csv(spec.path / "manifest.csv")[0]["file"]
    if damage == "delete":
        victim.unlink()
    else:
        victim.write_bytes(b"\x89PNG not really")
    with pytest.raises(PrlearnError, match="re-run scripts/render.py on this dataset"):
        load_bin(spec.path, 0, "train", ("crisp",), in_memory=True)
    if damage == "corrupt":
        victim.unlink()  # as the message says: delete the unreadable file, then render
    assert render_dataset(spec, progress=False).rendered > 0
    assert len(load_bin(spec.path, 0, "train", ("crisp",), in_memory=True)) > 0
    assert _images_and_manifest(spec.path) == reference
