"""scripts/recognize.py: a folder of frames (PNG, FITS, .npy) with their phase angles, through a run or its ONNX
export, into recognitions.csv; bad files reported in their rows, missing phases as one-line errors."""

from __future__ import annotations

import csv
import shutil

import numpy as np
import pytest
from astropy.io import fits

from prlearn.errors import PrlearnError
from prlearn.files import read_png, write_png
from prlearn.tasks.recognize import run_recognize
from tests.conftest import run_script


def _config(run, images, **changes) -> dict:
    return {"run": str(run), "images": str(images), "phases": None, "phase_key": None, "backend": None,
            "evaluation": None, "batch_size": 64, "threads": None, "progress": False, **changes}


def _rows(path) -> list[dict]:
    return list(csv.DictReader(open(path)))


@pytest.fixture(scope="module")
def test_frames(smoke_run, tmp_path_factory):
    """The run's own test images as a folder of PNGs with a phases CSV, and the evaluation's predictions of them."""
    _, run, _ = smoke_run
    predictions = _rows(run / "eval" / "predictions.csv")
    folder = tmp_path_factory.mktemp("frames")
    with open(folder / "phases.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["file", "phase_deg"])
        for i, row in enumerate(predictions):
            shutil.copy(row["image"], folder / f"frame_{i:04d}.png")
            writer.writerow([f"frame_{i:04d}.png", row["phase_deg"]])
    return run, folder, predictions


@pytest.mark.parametrize("backend", ["torch", "onnx"])
def test_the_script_gives_the_evaluations_predictions_frame_for_frame(test_frames, tmp_path, backend):
    run, folder, predictions = test_frames
    target = run if backend == "torch" else run / "onnx" / "recognizer.onnx"
    result = run_script("recognize", tmp_path, f"run={target}", f"images={folder}", f"phases={folder / 'phases.csv'}",
                        f"hydra.run.dir={tmp_path / 'out'}", "progress=false")
    assert result.returncode == 0, result.stderr[-2000:]
    rows = _rows(tmp_path / "out" / "recognitions.csv")
    assert [r["file"] for r in rows] == [f"frame_{i:04d}.png" for i in range(len(predictions))]
    for row, expected in zip(rows, predictions):
        if row["reason"] == "unknown object":  # the gate withholds the name; the probability is still there
            assert row["name"] == ""
        else:
            assert row["reason"] == "" and row["name"] == expected["predicted"]
        assert float(row["probability"]) == pytest.approx(float(expected["probability"]), abs=1e-5)
    assert f"{len(rows)} frames:" in result.stdout and "results:" in result.stdout


def test_png_fits_and_npy_of_the_same_pixels_give_the_same_answer(test_frames, tmp_path):
    run, folder, predictions = test_frames
    image = read_png(folder / "frame_0007.png")
    phase = float(predictions[7]["phase_deg"])
    frames = tmp_path / "frames"
    frames.mkdir()
    write_png(frames / "a.png", image)
    np.save(frames / "a.npy", image)
    hdu = fits.PrimaryHDU(image)
    hdu.header["PHASE"] = phase
    hdu.writeto(frames / "a.fits")
    (frames / "phases.csv").write_text(f"file,phase_deg\na.png,{phase}\na.npy,{phase}\na.fits,{phase}\n")
    run_recognize(_config(run, frames, phases=str(frames / "phases.csv")), tmp_path / "csv")
    rows = _rows(tmp_path / "csv" / "recognitions.csv")
    assert len(rows) == 3 and len({(r["name"], r["probability"], r["reason"]) for r in rows}) == 1
    run_recognize(_config(run, frames / "*.fits", phase_key="PHASE"), tmp_path / "key")
    assert _rows(tmp_path / "key" / "recognitions.csv")[0]["probability"] == rows[0]["probability"]


def test_a_bad_file_gets_its_row_and_the_rest_go_on(test_frames, tmp_path):
    run, folder, predictions = test_frames
    frames = tmp_path / "frames"
    frames.mkdir()
    shutil.copy(folder / "frame_0000.png", frames / "good.png")
    (frames / "cut.png").write_bytes((folder / "frame_0000.png").read_bytes()[:60])
    write_png(frames / "eight_bit.png", np.full((32, 32), 7, np.uint8))
    np.save(frames / "colour.npy", np.zeros((32, 32, 3), np.uint16))
    phase = predictions[0]["phase_deg"]
    (frames / "phases.csv").write_text("file,phase_deg\n" + "".join(
        f"{n},{phase}\n" for n in ("good.png", "cut.png", "eight_bit.png", "colour.npy")))
    report = run_recognize(_config(run, frames, phases=str(frames / "phases.csv")), tmp_path / "out")
    rows = {r["file"]: r for r in _rows(tmp_path / "out" / "recognitions.csv")}
    assert rows["good.png"]["reason"] in ("", "unknown object") and rows["good.png"]["probability"]
    assert rows["cut.png"]["reason"].startswith("unreadable: cannot read image") and "cut.png" in rows["cut.png"]["reason"]
    assert "dtype uint8 is not the stored convention" in rows["eight_bit.png"]["reason"]
    assert "colour.npy: a frame of shape (32, 32, 3)" in rows["colour.npy"]["reason"]
    assert report["frames"] == 4 and report["reasons"]["unreadable"] == 3


def test_missing_phases_are_one_line_errors_naming_the_file(test_frames, tmp_path):
    run, folder, _ = test_frames
    frames = tmp_path / "frames"
    frames.mkdir()
    shutil.copy(folder / "frame_0000.png", frames / "a.png")
    shutil.copy(folder / "frame_0001.png", frames / "b.png")
    (frames / "phases.csv").write_text("file,phase_deg\na.png,12.0\n")
    with pytest.raises(PrlearnError, match=r"^phases: .*phases.csv has no row for .*b.png"):
        run_recognize(_config(run, frames, phases=str(frames / "phases.csv")), tmp_path / "out")
    fits.PrimaryHDU(read_png(frames / "a.png")).writeto(tmp_path / "nokey.fits")
    with pytest.raises(PrlearnError, match=r"nokey.fits: no 'PHASE' keyword in the FITS header"):
        run_recognize(_config(run, tmp_path / "nokey.fits", phase_key="PHASE"), tmp_path / "out")
    with pytest.raises(PrlearnError, match=r"^phases / phase_key: give exactly one"):
        run_recognize(_config(run, frames), tmp_path / "out")
    (frames / "phases.csv").write_text("file,phase_deg\na.png,twelve\nb.png,1\n")
    with pytest.raises(PrlearnError, match=r"phases.csv line 2: phase_deg 'twelve' is not a number"):
        run_recognize(_config(run, frames, phases=str(frames / "phases.csv")), tmp_path / "out")
    assert not (tmp_path / "out" / "recognitions.csv").exists()  # refused before any inference or writing


def test_a_track_column_fuses_each_tracks_frames_in_the_csvs_order(test_frames, tmp_path):
    from prlearn import Recognizer

    run, folder, predictions = test_frames
    chosen = [12, 3, 40, 7, 25, 100, 2, 61]  # one track's frames, listed out of name order
    (folder / "tracks.csv").write_text("file,phase_deg,track\n" + "".join(
        f"frame_{i:04d}.png,{predictions[i]['phase_deg']},t1\n" for i in chosen))
    frames = tmp_path / "frames"
    frames.mkdir()
    for i in chosen:
        shutil.copy(folder / f"frame_{i:04d}.png", frames)
    report = run_recognize(_config(run, frames, phases=str(folder / "tracks.csv")), tmp_path / "out")
    rows = _rows(tmp_path / "out" / "recognitions.csv")
    assert [r["file"] for r in rows] == [f"frame_{i:04d}.png" for i in chosen]  # the CSV's order, not the names'
    track = Recognizer.load(run).track()
    for i in chosen:
        track.update(read_png(folder / f"frame_{i:04d}.png"), float(predictions[i]["phase_deg"]))
    assert report["tracks"]["t1"] == {"name": track.name, "frames": track.frames, "decided_at": track.decided_at,
                                      "novel": track.novel}
    assert {r["track_frames"] for r in rows} == {str(len(chosen))}


def test_damaged_npy_and_fits_files_are_rows_not_crashes(test_frames, tmp_path):
    run, folder, predictions = test_frames
    frames = tmp_path / "frames"
    frames.mkdir()
    (frames / "empty.npy").write_bytes(b"")
    hdu = fits.PrimaryHDU(read_png(folder / "frame_0000.png"))
    hdu.header["PHASE"] = 20.0
    hdu.writeto(frames / "whole.fits")
    (frames / "cut.fits").write_bytes((frames / "whole.fits").read_bytes()[:3000])
    (frames / "phases.csv").write_text("file,phase_deg\nempty.npy,20\nwhole.fits,20\ncut.fits,20\n")
    report = run_recognize(_config(run, frames, phases=str(frames / "phases.csv")), tmp_path / "out")
    rows = {r["file"]: r for r in _rows(tmp_path / "out" / "recognitions.csv")}
    assert rows["empty.npy"]["reason"].startswith("unreadable: ") and "empty.npy" in rows["empty.npy"]["reason"]
    assert rows["cut.fits"]["reason"].startswith("unreadable: ") and "cut.fits" in rows["cut.fits"]["reason"]
    assert rows["whole.fits"]["probability"] and report["frames"] == 3
