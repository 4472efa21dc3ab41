"""What ``scripts/transfer.py`` writes: a trained run scored on renders of other meshes of its objects (images, and
with ``tracks`` also tracks, fused with the fusion the run's evaluation fitted)."""

from __future__ import annotations

from pathlib import Path

from prlearn.catalog import load_catalog
from prlearn.config import dataset_spec, with_renders
from prlearn.errors import require
from prlearn.files import check_name, write_csv, write_json
from prlearn.learn.checkpoints import load_recognizer
from prlearn.learn.fusion import FittedFusion
from prlearn.learn.run import eval_dir, load_run_config
from prlearn.learn.track_evaluation import BY_FRAMES_COLUMNS, TrackEvalConfig, by_frames_rows
from prlearn.learn.transfer import evaluate_track_transfer, evaluate_transfer
from prlearn.render.spec import DatasetSpec
from prlearn.runs import REPORT, TRACK_FUSION, Evaluation
from prlearn.schema import check_types
from prlearn.tasks.evaluation import member_runs
from prlearn.viz.recognition import plot_track_accuracy


def _objects(cfg: dict, classes: tuple[str, ...]) -> list[str]:
    """The configured objects, or those of the catalog file the run knows; each must be one of the run's classes."""
    catalog = cfg["catalog"]["path"]
    require(catalog is not None, "catalog.path: missing: the catalog YAML of the other meshes (entries named as the"
            " run's objects)")
    names = list(cfg["objects"]) or [o.name for o in load_catalog(catalog) if o.name in classes]
    unknown = sorted(set(names) - set(classes))
    require(names and not unknown, f"objects: {unknown or 'none'} of {catalog} among the run's classes {list(classes)}")
    return names


def _own_accuracy(evaluation: Path) -> dict[tuple[str, str], float]:
    """(object, sensor) -> the networks' accuracy on the run's own test images (``evaluation``, ``RUN/eval`` by
    default; empty before ``scripts/evaluate.py`` has run)."""
    if not (evaluation / REPORT).is_file():
        return {}
    return {(r.object, r.sensor): r.accuracy for r in Evaluation.open(evaluation).by_object}


def run_transfer(cfg: dict, out: Path) -> dict:
    """Render the other meshes like the run's dataset (test only), score the run on them; returns the report."""
    check_types(cfg, {"run_dir": str, "objects": list[str], "images_per_object_per_bin": int, "seed": int,
                      "min_extent_px": float, "progress": bool, "overwrite": bool, "fusion": str | None,
                      "members": list[str], "eval_dir": str | None})
    require(cfg["images_per_object_per_bin"] >= 1, "images_per_object_per_bin: must be >= 1")
    run_cfg = load_run_config(Path(cfg["run_dir"]))
    members = member_runs(cfg["run_dir"], cfg["members"])
    require(not members or cfg["eval_dir"], "eval_dir: an ensemble's transfer needs the ensemble's evaluation "
            "(scripts/evaluate.py run_dir=RUN members=[...] out=DIR), for its fusion and its own test accuracy")
    evaluation = Path(cfg["eval_dir"]) if cfg["eval_dir"] else eval_dir(Path(cfg["run_dir"]))
    track_settings = _track_settings(cfg, run_cfg, evaluation)
    recognizer = load_recognizer(Path(cfg["run_dir"]), members=members)
    objects = _objects(cfg, recognizer.class_names)
    catalog = Path(cfg["catalog"]["path"])
    name = check_name(f"{run_cfg['dataset']['name']}_{catalog.stem}", "catalog.path", "dataset name")
    test_only = {"train": 0.0, "val": 0.0, "test": 1.0}
    spec = dataset_spec(with_renders(run_cfg, cfg["paths"]["renders"]), "transfer", name=name, splits=test_only,
                        catalog_path=str(catalog.resolve()), objects=objects, seed=cfg["seed"],
                        images_per_object_per_bin=cfg["images_per_object_per_bin"])
    track_set = None if track_settings is None else _track_set(cfg, run_cfg, track_settings[0], objects, catalog, name)
    report = evaluate_transfer(recognizer, spec, dataset_spec(run_cfg), tuple(run_cfg["data"]["sensors"]),
                               min_extent_px=cfg["min_extent_px"], progress=cfg["progress"],
                               overwrite=cfg["overwrite"])
    own = _own_accuracy(evaluation)
    for row in report["accuracy_by_object"]:  # beside each figure, the same object's own test images
        row["own_test_accuracy"] = own.get((row["object"], row["sensor"]))
    report = {"run_dir": cfg["run_dir"], "members": [str(m) for m in members], "catalog": str(catalog),
              "dataset": str(spec.path), **report}
    for table in ("accuracy_by_bin", "accuracy_by_object", "by_object_and_bin", "taken_for"):
        write_csv(out / f"{table}.csv", report[table], list(report[table][0]))
    if track_settings is not None:
        config, fitted = track_settings
        report["tracks"] = {"dataset": str(track_set.path), **evaluate_track_transfer(
            recognizer, track_set, tuple(run_cfg["data"]["sensors"]), fitted.fusion, fitted.gate,
            config.frames_reported, config.error_rate, out, progress=cfg["progress"], overwrite=cfg["overwrite"])}
        _write_track_outputs(out, report["tracks"], f"Tracks of {catalog.name}")
    write_json(out / "report.json", report)
    return report


def _write_track_outputs(out: Path, tracks: dict, title: str) -> None:
    """``tracks_accuracy_by_frames.csv``, ``tracks_accuracy_by_object.csv`` and ``tracks_accuracy.png`` (its path
    added to ``tracks`` as ``figure``)."""
    write_csv(out / "tracks_accuracy_by_frames.csv", by_frames_rows(tracks["accuracy_by_frames"]), BY_FRAMES_COLUMNS)
    write_csv(out / "tracks_accuracy_by_object.csv", tracks["accuracy_by_object"], list(tracks["accuracy_by_object"][0]))
    tracks["figure"] = str(plot_track_accuracy(tracks["accuracy_by_frames"], out / "tracks_accuracy.png", title))


def _track_settings(cfg: dict, run_cfg: dict, evaluation: Path) -> tuple[TrackEvalConfig, FittedFusion] | None:
    """The run's ``tracks`` group with ``cfg["tracks"]``'s changes (``{}``: none) and the fitted fusion and novelty
    gate of ``cfg["fusion"]`` (null: the evaluation's, ``RUN/eval/track_fusion.json`` by default); None when
    ``tracks`` is null.
    Read before the networks and the meshes are, so a bad value costs nothing."""
    # Imported here, not at the top: importing it registers the learning config groups, one of them named
    # ``tracks``, and while that group is registered Hydra reads ``tracks=VALUE`` on the command line as a choice of
    # it instead of a value of this script's own ``tracks`` key.
    from prlearn.config.learning import track_config

    changes = cfg["tracks"]
    if changes is None:
        return None
    require(isinstance(changes, dict), f"tracks: must be null or a mapping of tracks keys to change ({{}}: the "
            f"run's own), got {changes!r}")
    return track_config(run_cfg, changes), FittedFusion.read(cfg["fusion"] or evaluation / TRACK_FUSION)


def _track_set(cfg: dict, run_cfg: dict, config: TrackEvalConfig, objects: list[str], catalog: Path,
               name: str) -> DatasetSpec:
    """Tracks of the other meshes, sampled as ``config`` says: test-only, from the transfer's seed."""
    from prlearn.config.learning import track_spec  # not at the top: see _track_settings

    return track_spec(with_renders(run_cfg, cfg["paths"]["renders"]), config, name=f"{name}_{config.name}",
                      splits={"train": 0.0, "val": 0.0, "test": 1.0}, catalog_path=str(catalog.resolve()),
                      objects=objects, seed=cfg["seed"], images_per_object_per_bin=config.tracks_per_object_per_bin)
