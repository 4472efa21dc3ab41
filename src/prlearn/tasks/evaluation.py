"""Evaluate and export a trained run (``scripts/evaluate.py``, ``export_onnx.py``; ``pipeline.py`` after training).

Both read only the run folder (``prlearn.learn.run``) and write into it (an evaluation's ``out``: another
folder). The run folder and the arguments are checked before the learning layer is imported: torch, Lightning and
torchmetrics take seconds to load, and a mistyped ``run_dir`` should fail at once.
"""

from __future__ import annotations

from pathlib import Path

from prlearn.errors import require
from prlearn.files import writable_folder, write_json
from prlearn.learn.run import load_run_config


def run_evaluate(run_dir: str | Path, source: str = "checkpoint", progress: bool = True, routing: str | None = None,
                 renders: str | Path | None = None, tracks: dict | None = None, overwrite: bool = False,
                 out: str | Path | None = None, sensor_sweep: dict | None = None, members: list | None = None) -> dict:
    """Evaluate a trained run into ``RUN/eval/`` (``renders``: where its datasets are; None: the run's;
    ``tracks``: keys of the ``tracks`` group that replace the run's, e.g. another ``novel_seed``;
    ``overwrite``: its test-only sets rendered again, ``prlearn.learn.evaluation.evaluate_run``;
    ``out``: another folder for the report, so an evaluation with other settings leaves ``RUN/eval/`` as it was;
    ``sensor_sweep``: keys of ``eval.sensor_sweep`` that replace the run's, e.g. another ``seed`` and ``name``;
    ``members``: other runs averaged with this one per bin, a deep ensemble, whose report goes to ``out``)."""
    require(isinstance(overwrite, bool), f"overwrite: must be true or false, got {overwrite!r}")
    for key, changes in (("tracks", tracks), ("sensor_sweep", sensor_sweep)):
        require(changes is None or isinstance(changes, dict),
                f"{key}: must be null or a mapping of the keys to change, got {changes!r}")
    require(out is None or (isinstance(out, str | Path) and str(out).strip() != ""),
            f"out: must be a folder or null, got {out!r}")
    members = member_runs(run_dir, members)
    require(not members or out is not None, "out: an ensemble's report needs a folder of its own (out=DIR); "
            "RUN/eval is the run's own networks' report")
    cfg = load_run_config(Path(run_dir))
    writable_folder(Path(out) if out is not None else Path(run_dir) / "eval", "out")  # before minutes of work
    from prlearn.config.learning import eval_settings  # the learning layer, once the run is known to exist
    from prlearn.learn.evaluation import evaluate_run

    if tracks:
        cfg = {**cfg, "tracks": {**(cfg.get("tracks") or {}), **tracks}}
    if sensor_sweep:
        own = cfg["eval"].get("sensor_sweep")
        require(own is not None, "sensor_sweep: the run has no eval.sensor_sweep to change")
        cfg = {**cfg, "eval": {**cfg["eval"], "sensor_sweep": {**own, **sensor_sweep}}}
    settings = eval_settings(cfg, renders)
    return evaluate_run(run_dir, settings, source=source, progress=progress, routing=routing, overwrite=overwrite,
                        out=out, members=members)


def member_runs(run_dir: str | Path, members: list | None) -> tuple[Path, ...]:
    """The ensemble members' run folders (``members=[RUN2, ...]``), each checked to be a training run other than
    ``run_dir`` (a run averaged with itself is the run)."""
    require(members is None or (isinstance(members, list | tuple) and all(isinstance(m, str) and m.strip()
                                                                           for m in members)),
            f"members: must be a list of run folders, got {members!r}")
    for member in members or ():
        require((Path(member) / "config.yaml").is_file(),
                f"members: {member} is not a training run (no config.yaml); pass folders scripts/train.py printed")
        require(Path(member).resolve() != Path(run_dir).resolve(), f"members: {member} is run_dir itself; "
                "an ensemble's members are other runs (e.g. trained with another seed)")
    return tuple(Path(m) for m in members or ())


def run_export(run_dir: str | Path, routing: str | None = None, renders: str | Path | None = None,
               members: list | None = None, out: str | Path | None = None) -> dict:
    """Export a trained run to ``RUN/onnx/`` (``prlearn.learn.export``), checked on its own test images; with
    ``members``, the deep ensemble of its networks and theirs (``prlearn.learn.ensemble``) to ``out``."""
    run_dir = Path(run_dir)
    members = member_runs(run_dir, members)
    require(not members or out is not None, "out: an ensemble's ONNX files need a folder of their own (out=DIR); "
            "RUN/onnx holds the run's own networks")
    cfg = load_run_config(run_dir)
    writable_folder(Path(out) if out else run_dir / "onnx", "out")
    from prlearn.config import dataset_spec, with_renders  # the learning layer, once the run is known to exist
    from prlearn.learn.checkpoints import load_recognizer
    from prlearn.learn.export import export_recognizer, parity_images
    from prlearn.recognition.recognizer import gates_of_run, gates_path
    from prlearn.runs import Run

    cfg = with_renders(cfg, renders)
    images, phase_deg = parity_images(dataset_spec(cfg).path, cfg["data"]["sensors"][0])
    recognizer = load_recognizer(run_dir, routing, members)
    folder = Path(out) if out else run_dir / "onnx"
    report = export_recognizer(recognizer, folder, images, phase_deg)
    # The gates an ONNX-only user needs (prlearn.Recognizer.load of the graph): an ensemble's come from its own
    # evaluation (out=DIR of scripts/evaluate.py, beside which its graph is exported), a run's from RUN/eval.
    gates = gates_of_run(Run.open(run_dir), recognizer.class_names, Path(out) if members else None)
    write_json(gates_path(folder / "recognizer.onnx"), gates)
    report["files"].append(str(gates_path(folder / "recognizer.onnx")))
    write_json(folder / "export.json", report)
    return report
