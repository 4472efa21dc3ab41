"""The one dataset reader: typed manifest columns, the image convention, and one-line errors on bad folders."""

import csv

import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.files import read_csv, read_png
from prlearn.render.store import StoredDataset, to_unit


def test_manifest_columns_are_typed_and_match_the_csv(dataset):
    store = StoredDataset.open(dataset)
    rows = read_csv(dataset / "manifest.csv")
    m = store.manifest
    assert len(m) == len(rows) == 2 * 2 * 4
    assert m["bin"].dtype == np.int64 and m["phase_deg"].dtype == np.float64 and m["seed"].dtype == np.uint64
    assert [int(s) for s in m["seed"]] == [int(r["seed"]) for r in rows]  # 64-bit seeds survive
    assert list(m["file"]) == [r["file"] for r in rows]
    assert np.allclose(m["phase_deg"], [float(r["phase_deg"]) for r in rows])
    assert m.class_names() == ("voyager", "bennu")  # label order, the network's classes
    test = m.where("test", 1)
    assert len(test) == 2 and set(test["split"]) == {"test"} and set(test["bin"]) == {1}
    assert store.sensors == ("blurry", "crisp") and store.camera().width == 24


def test_unit_images_are_the_stored_values_over_65535(dataset):
    store = StoredDataset.open(dataset)
    files = store.manifest["file"][:3]
    unit = store.read_unit("crisp", files)
    raw = np.stack([read_png(dataset / "crisp" / f) for f in files])
    assert unit.shape == (3, 1, 24, 24) and unit.dtype == np.float32
    assert np.array_equal(unit[:, 0], raw.astype(np.float32) / 65535.0)
    assert to_unit(np.array([0, 65535], dtype=np.uint16)).tolist() == [0.0, 1.0]


def test_unknown_sensor_is_named_with_the_field(dataset):
    with pytest.raises(PrlearnError, match="no 'infrared' sensor folder \\(study.sensors names it"):
        StoredDataset.open(dataset).require_sensor("infrared", "study.sensors")


def test_a_non_number_in_a_numeric_column_is_named(dataset):
    path = dataset / "manifest.csv"
    text = path.read_text().splitlines()
    header = text[0].split(",")
    cells = text[1].split(",")
    cells[header.index("phase_deg")] = "abc"
    path.write_text("\n".join([text[0], ",".join(cells), *text[2:]]) + "\n")
    with pytest.raises(PrlearnError, match="column 'phase_deg' holds a value that is not a number"):
        StoredDataset.open(dataset)


def test_missing_dataset_folder(tmp_path):
    with pytest.raises(PrlearnError, match="dataset folder not found: .*render it with scripts/render.py"):
        StoredDataset.open(tmp_path / "nothing")


def test_foreign_folder_is_not_a_dataset(tmp_path):
    (tmp_path / "photos").mkdir()
    (tmp_path / "photos" / "manifest.csv").write_text("a,b\n1,2\n")
    with pytest.raises(PrlearnError, match="is not a complete prlearn dataset"):
        StoredDataset.open(tmp_path / "photos")


def test_manifest_missing_columns(dataset):
    path = dataset / "manifest.csv"
    rows = list(csv.DictReader(path.open()))
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[c for c in rows[0] if c != "phase_deg"], extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    with pytest.raises(PrlearnError, match=r"manifest.csv: missing column\(s\) \['phase_deg'\]"):
        StoredDataset.open(dataset)


def test_a_row_with_missing_fields_is_named_by_line(dataset):
    path = dataset / "manifest.csv"
    lines = path.read_text().splitlines()
    lines[3] = ",".join(lines[3].split(",")[:-2])
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(PrlearnError, match=r"manifest.csv: line 4 has \d+ fields where the header has \d+"):
        StoredDataset.open(dataset)
