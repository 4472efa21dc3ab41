"""A damaged manifest is never half-read: every reader and every rerun checks it against the dataset's config, and
a rerun of the render repairs it from the chunks' parts."""

from __future__ import annotations

import csv
import shutil

import pytest

from prlearn.errors import PrlearnError
from prlearn.learn.data import load_bin
from prlearn.render import render_dataset
from prlearn.render.store import StoredDataset


def _rows(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        return next(reader), list(reader)


def _write(path, header, rows):
    with open(path, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)


def _damage(path, how: str) -> None:
    header, rows = _rows(path)
    col = {name: i for i, name in enumerate(header)}
    if how == "row deleted":
        rows = rows[:3] + rows[4:]
    elif how == "row duplicated":
        rows = rows[:3] + [rows[2]] + rows[3:]
    elif how == "another object's label":
        other = next(r[col["label"]] for r in rows if r[col["object"]] != rows[0][col["object"]])
        rows[0][col["label"]] = other
    elif how == "phase NaN":
        rows[1][col["phase_deg"]] = "nan"
    elif how == "file outside the dataset":
        rows[2][col["file"]] = "../../../etc/passwd"
    elif how == "another row's file":
        rows[2][col["file"]] = rows[3][col["file"]]
    elif how == "an object not rendered":
        rows[0][col["object"]] = "hubble"
        rows[0][col["file"]] = rows[0][col["file"]].replace(rows[4][col["object"]], "hubble")
    _write(path, header, rows)


DAMAGE = ["row deleted", "row duplicated", "another object's label", "phase NaN", "file outside the dataset",
          "another row's file", "an object not rendered"]
MESSAGE = {"row deleted": r"rows of .* where the dataset's config implies", "row duplicated": r"listed twice",
           "another object's label": r"labels and objects do not pair one to one",
           "phase NaN": r"line 3: phase_deg is not a finite number", "file outside the dataset": r"line 4: file is not",
           "another row's file": r"line 4: file is not", "an object not rendered": r"file is not|not among those"}


@pytest.fixture
def damaged(dataset, tmp_path):
    def make(how: str):
        copy = tmp_path / "copy" / dataset.name
        shutil.copytree(dataset, copy)
        _damage(copy / "manifest.csv", how)
        return copy
    return make


@pytest.mark.parametrize("how", DAMAGE)
def test_a_damaged_manifest_is_refused_by_every_reader_naming_the_file(damaged, how):
    path = damaged(how)
    with pytest.raises(PrlearnError, match=rf"^{path / 'manifest.csv'}.*({MESSAGE[how]})"):
        StoredDataset.open(path)
    with pytest.raises(PrlearnError, match=rf"^{path / 'manifest.csv'}"):
        load_bin(path, 0, "train", ("crisp",))


@pytest.mark.parametrize("how", ["row deleted", "row duplicated", "another object's label", "phase NaN"])
def test_a_rerun_merges_a_damaged_manifest_again_from_its_parts(tiny_spec, dataset, how, caplog):
    before = (dataset / "manifest.csv").read_bytes()
    _damage(dataset / "manifest.csv", how)
    report = render_dataset(tiny_spec(), progress=False)
    assert report.complete and report.rendered == 0
    assert (dataset / "manifest.csv").read_bytes() == before  # the parts hold the truth: byte-identical again
    assert "merging the manifest again from the chunks' parts" in caplog.text


def test_a_damaged_part_is_named_when_the_manifest_is_merged(tiny_spec, dataset):
    part = sorted((dataset / "parts").glob("chunk_*.csv"))[0]
    _damage(part, "phase NaN")
    (dataset / "manifest.csv").unlink()
    with pytest.raises(PrlearnError, match=r"manifest.csv line \d+: phase_deg is not a finite number, merged from the "
                       r"chunks' parts in .*parts; render the dataset again with overwrite=true"):
        render_dataset(tiny_spec(), progress=False)
    assert not (dataset / "manifest.csv").exists()  # not complete: no reader takes it
    assert render_dataset(tiny_spec(), progress=False, overwrite=True).complete
