"""What ``scripts/recognize.py`` does: a trained run (or its ``recognizer.onnx``) on a folder of frames.

Frames: every PNG, FITS or ``.npy`` file of a folder, or those a glob matches, in the phases CSV's row order (a
track's frames in the order they were taken), else sorted by name. Phase angle per frame: from a CSV
(``phases=FILE``, columns ``file,phase_deg`` and optionally ``track``; ``file`` relative to the folder, or the file
name alone) or from a FITS header keyword (``phase_key=PHASE``). Writes ``recognitions.csv`` (one row per frame:
name or empty, probability, novel, reason, bin; with a ``track`` column, also each track's fused decision) and
returns a summary. A frame that cannot be read gets its row, with the reason, and the rest go on; a frame without
a phase angle is a one-line error before any inference.
"""

from __future__ import annotations

import glob
import os
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from prlearn.errors import PrlearnError, first_line, require
from prlearn.files import read_csv, writable_folder, write_csv
from prlearn.recognition import Recognition, Recognizer, Track
from prlearn.recognition.frames import FITS_SUFFIXES, SUFFIXES, fits_phase, read_frame
from prlearn.recognition.recognizer import check_dtype, phase_angles
from prlearn.schema import check_types

COLUMNS = ["file", "name", "probability", "novel", "reason", "bin", "phase_deg"]
TRACK_COLUMNS = ["track", "track_name", "track_frames", "track_decided_at", "track_novel"]


@dataclass(frozen=True)
class Frame:
    """One frame file (``file``: as the CSV and ``recognitions.csv`` name it, relative to the folder), its phase
    angle (degrees) and its track (None: frames are independent)."""

    path: Path
    file: str
    phase_deg: float
    track: str | None = None


def frame_files(images: str) -> list[Path]:
    """The frame files of a folder (its PNG, FITS and ``.npy`` files) or of a glob, sorted by path."""
    require(isinstance(images, str) and images.strip(), "images: missing; pass images=DIR or images='DIR/*.fits'")
    folder = Path(images)
    if folder.is_dir():
        with os.scandir(folder) as entries:  # the entries' types without a stat call each
            files = [folder / e.name for e in entries if e.is_file() and os.path.splitext(e.name)[1].lower() in SUFFIXES]
    else:
        files = [Path(p) for p in glob.glob(images, recursive=True) if Path(p).is_file()]
        require(files or any(c in images for c in "*?["), f"images: {images} is neither a folder nor a glob of files")
    files = [Path(p) for p in sorted(map(str, files))]  # sorting strings: a tenth of the time of sorting paths
    require(files, f"images: no {'/'.join(SUFFIXES)} files in {images}")
    return files


def _phase_table(path: Path) -> dict[str, tuple[float, str | None]]:
    """file -> (phase_deg, track) of a phases CSV, in its row order; one-line errors name the file and the row."""
    require(path.is_file(), f"phases: {path} not found")
    try:
        rows = read_csv(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise PrlearnError(f"phases: {path}: not a readable CSV ({first_line(exc)})") from None
    require(rows and {"file", "phase_deg"} <= set(rows[0]), f"phases: {path} needs the columns file,phase_deg "
            "(and optionally track)")
    table = {}
    for i, row in enumerate(rows):
        try:
            phase = float(row["phase_deg"])
        except (TypeError, ValueError):
            raise PrlearnError(f"phases: {path} line {i + 2}: phase_deg {row['phase_deg']!r} is not a number") from None
        require(np.isfinite(phase), f"phases: {path} line {i + 2}: phase_deg must be finite, got {phase}")
        table[row["file"]] = (phase, (row.get("track") or None))
    return table


def frames_with_phases(files: list[Path], root: Path | None, phases: str | None, phase_key: str | None) -> list[Frame]:
    """Each file with its phase angle (and track) from the CSV or the FITS header; a file with none is an error."""
    require((phases is None) != (phase_key is None), "phases / phase_key: give exactly one: phases=FILE (a CSV of "
            "file,phase_deg[,track]) or phase_key=KEYWORD (the FITS header keyword that holds the phase angle)")
    if phase_key is not None:
        require(isinstance(phase_key, str) and phase_key.strip(), f"phase_key: must be a FITS keyword, got {phase_key!r}")
        for f in files:
            require(f.suffix.lower() in FITS_SUFFIXES, f"{f}: phase_key reads FITS headers; give this file's phase in "
                    "a CSV instead (phases=FILE)")
        return [Frame(f, _name(f, root), fits_phase(f, phase_key)) for f in files]
    table = _phase_table(Path(phases))
    order = {name: i for i, name in enumerate(table)}
    out = []
    for f in files:
        key = _name(f, root)
        name = key if key in table else f.name
        require(name in table, f"phases: {phases} has no row for {f} (file column: {key!r})")
        out.append((order[name], Frame(f, key, *table[name])))
    return [frame for _, frame in sorted(out, key=lambda item: item[0])]  # the CSV's order: a track's frame order


def _name(path: Path, root: Path | None) -> str:
    """A frame's name in the CSVs: its file name in the folder of frames (the path as given for a glob)."""
    return path.name if root is not None else str(path)


def _read(frame: Frame) -> np.ndarray | str:
    """The frame's pixels, or the one-line reason it cannot be read."""
    try:
        image = read_frame(frame.path)
        check_dtype(image.dtype, str(frame.path))  # here, so that a frame of another type is its own row
        return image
    except PrlearnError as exc:
        return f"unreadable: {exc}"


def recognize_frames(recognizer: Recognizer, frames: list[Frame], batch_size: int = 256,
                     progress: bool = True) -> list[Recognition | str]:
    """Each frame's :class:`Recognition`, or the reason its file could not be read; frames are read and recognised
    in batches of ``batch_size`` (frames of one size share a network call)."""
    out: list[Recognition | str] = []
    bar = tqdm(total=len(frames), desc="recognize", unit="frame", disable=not progress)
    chunks = [frames[i:i + batch_size] for i in range(0, len(frames), batch_size)]
    # The next chunk's files are read and decoded (OpenCV and astropy release the GIL) while this one is inferred.
    with ThreadPoolExecutor(max_workers=1) as reader:
        pending = reader.submit(_read_all, chunks[0]) if chunks else None
        for k, chunk in enumerate(chunks):
            pixels = pending.result()
            pending = reader.submit(_read_all, chunks[k + 1]) if k + 1 < len(chunks) else None
            out += _recognize_chunk(recognizer, chunk, pixels)
            bar.update(len(chunk))
    bar.close()
    return out


def _read_all(chunk: list[Frame]) -> list[np.ndarray | str]:
    return [_read(f) for f in chunk]


def _recognize_chunk(recognizer: Recognizer, chunk: list[Frame], pixels: list) -> list[Recognition | str]:
    """The answers for one chunk of frames: those of one size and type share a network call."""
    answers: list[Recognition | str] = [p if isinstance(p, str) else "" for p in pixels]
    shapes = {p.shape + (p.dtype.str,) for p in pixels if not isinstance(p, str)}
    for shape in shapes:
        rows = [i for i, p in enumerate(pixels) if not isinstance(p, str) and p.shape + (p.dtype.str,) == shape]
        try:
            batch = recognizer.recognize(np.stack([pixels[i] for i in rows])[:, None],
                                         phase_angles([chunk[i].phase_deg for i in rows], len(rows)))
        except PrlearnError as exc:  # e.g. a size the exported graph does not take: these rows, not the job
            batch = [str(exc)] * len(rows)
        for i, answer in zip(rows, batch):
            answers[i] = answer
    return answers


def _row(frame: Frame, answer: Recognition | str) -> dict:
    file = frame.file
    if isinstance(answer, str):
        return {"file": file, "name": "", "probability": "", "novel": "", "reason": answer, "bin": "",
                "phase_deg": frame.phase_deg}
    return {"file": file, "name": answer.name or "", "probability": "" if np.isnan(answer.probability) else
            f"{answer.probability:.6g}", "novel": answer.novel, "reason": answer.reason or "",
            "bin": "" if answer.bin is None else answer.bin, "phase_deg": frame.phase_deg}


def fuse_tracks(recognizer: Recognizer, frames: list[Frame], answers: list) -> dict[str, Track]:
    """Each track's frames (in file order) fused into one :class:`Track`."""
    tracks: dict[str, Track] = {}
    for frame, answer in zip(frames, answers):
        if frame.track is None:
            continue
        track = tracks.setdefault(frame.track, recognizer.track())
        if not isinstance(answer, str):
            track.add(answer)
    return tracks


def run_recognize(cfg: dict, out: Path) -> dict:
    """Recognise a folder of frames with a run (``cfg``: ``conf/recognize.yaml``); writes ``out/recognitions.csv``."""
    check_types(cfg, {"run": str, "images": str, "phases": str | None, "phase_key": str | None,
                      "backend": str | None, "evaluation": str | None, "batch_size": int, "threads": int | None,
                      "progress": bool})
    require(cfg["batch_size"] >= 1, f"batch_size: must be >= 1, got {cfg['batch_size']}")
    writable_folder(out, "hydra.run.dir")  # before any work: not after the inference
    files = frame_files(cfg["images"])
    root = Path(cfg["images"]) if Path(cfg["images"]).is_dir() else None
    frames = frames_with_phases(files, root, cfg["phases"], cfg["phase_key"])
    recognizer = Recognizer.load(cfg["run"], cfg["backend"], evaluation=cfg["evaluation"], threads=cfg["threads"],
                                 batch_size=cfg["batch_size"])
    has_tracks = any(f.track is not None for f in frames)
    if has_tracks:
        recognizer.track()  # the one-line error for a run without a fitted fusion, before any inference
    answers = recognize_frames(recognizer, frames, cfg["batch_size"], cfg["progress"])
    rows = [_row(f, a) for f, a in zip(frames, answers)]
    tracks = fuse_tracks(recognizer, frames, answers) if has_tracks else {}
    for row, frame in zip(rows, frames):
        if has_tracks:
            track = tracks.get(frame.track)
            row |= {"track": frame.track or "", "track_name": (track.name or "") if track else "",
                    "track_frames": track.frames if track else "", "track_novel": "" if track is None or
                    track.novel is None else track.novel,
                    "track_decided_at": "" if track is None or track.decided_at is None else track.decided_at}
    write_csv(out / "recognitions.csv", rows, COLUMNS + (TRACK_COLUMNS if has_tracks else []))
    return summary(rows, tracks, out / "recognitions.csv")


def summary(rows: list[dict], tracks: dict[str, Track], path: Path) -> dict:
    """Counts per name and per reason, and per track its decision."""
    return {"frames": len(rows), "csv": str(path),
            "names": dict(Counter(r["name"] for r in rows if r["name"]).most_common()),
            "reasons": dict(Counter(r["reason"].split(":")[0] for r in rows if r["reason"]).most_common()),
            "tracks": {k: {"name": t.name, "frames": t.frames, "decided_at": t.decided_at, "novel": t.novel}
                       for k, t in tracks.items()}}


def summary_lines(report: dict) -> list[str]:
    lines = [f"{report['frames']} frames: " + (", ".join(f"{n} {c}" for n, c in report["names"].items()) or "no names")]
    if report["reasons"]:
        lines.append("no answer: " + ", ".join(f"{r} {c}" for r, c in report["reasons"].items()))
    for key, t in report["tracks"].items():
        verdict = "unknown object" if t["novel"] else (t["name"] or "undecided")
        lines.append(f"track {key}: {verdict} after {t['frames']} frames"
                     + (f" (decided at frame {t['decided_at']})" if t["decided_at"] else ""))
    lines.append(f"results: {report['csv']}")
    return lines
