"""The composition root's configuration of training and evaluation: the ``model``, ``optim``, ``stream`` and
``tracks`` groups' defaults (registered in Hydra's ConfigStore on import, as :mod:`prlearn.config` registers
the dataset groups), and the composed ``conf/train.yaml`` / a run's saved config turned into
:class:`~prlearn.learn.training.TrainSettings` and :class:`~prlearn.learn.evaluation.EvalSettings`.

Imported by the learning tasks only: it imports the learning layer (PyTorch Lightning).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from prlearn.config import dataset_spec, group_defaults, register_group_defaults, with_renders
from prlearn.errors import require
from prlearn.files import check_name
from prlearn.learn.evaluation import EvalSettings
from prlearn.learn.model import ModelConfig
from prlearn.learn.module import Recipe
from prlearn.learn.recognizer import ROUTINGS
from prlearn.learn.robustness import SWEPT, SensorSweep
from prlearn.learn.run import checkpoint_path, done_path
from prlearn.learn.stream import StreamSettings
from prlearn.learn.track_evaluation import TrackEval, TrackEvalConfig
from prlearn.learn.training import DataSettings, TrainSettings
from prlearn.render.sensor import SensorRanges
from prlearn.render.spec import DatasetSpec
from prlearn.render.tracks import TrackSampling
from prlearn.schema import build, check_types, defaults_of, field_types


def learning_group_defaults() -> dict[tuple[str, str], object]:
    """(group, option) -> the node registered for it, for the learning groups."""
    return {
        ("model", "five_conv"): defaults_of(ModelConfig()),
        ("optim", "default"): defaults_of(Recipe()),
        ("stream", "default"): defaults_of(StreamSettings()),
        ("tracks", "default"): defaults_of(TrackEvalConfig()),
    }


def schema_defaults() -> dict[str, dict]:
    """The schema dataclasses' defaults as a run config nests them ({group: node}), for the mapping groups."""
    groups = {**group_defaults(), **learning_group_defaults()}
    return {group: node for (group, _), node in groups.items() if isinstance(node, dict)}


register_group_defaults(learning_group_defaults())


def outlier_spec(cfg: dict) -> DatasetSpec | None:
    """The outlier-exposure dataset of a run (``data.outliers``), or None when ``optim.outlier_weight`` is 0.

    Rendered like the run's dataset (same camera, sensors, bins, extents), all images in
    the train split, from the random objects of ``catalog.path: outliers``.
    """
    if not float(cfg["optim"].get("outlier_weight", Recipe().outlier_weight)):
        return None
    settings = cfg["data"].get("outliers")
    require(isinstance(settings, dict) and settings,
            "optim.outlier_weight > 0 needs data.outliers: {images_per_object_per_bin: N, seed: S}")
    return dataset_spec(cfg, "data.outliers", name=f"{cfg['dataset']['name']}_outliers",
                        splits={"train": 1.0, "val": 0.0, "test": 0.0}, objects=[], catalog_path="outliers", **settings)


def bins_to_train(cfg: dict) -> tuple[int, ...]:
    """``bin=all`` (default) or one bin index."""
    num_bins = len(cfg["bins"])
    choice = cfg.get("bin", "all")
    if choice == "all":
        return tuple(range(num_bins))
    require(isinstance(choice, int) and not isinstance(choice, bool) and 0 <= choice < num_bins,
            f"bin: must be 'all' or an index 0..{num_bins - 1}, got {choice!r}")
    return (choice,)


def data_settings(cfg: dict) -> DataSettings:
    data = {k: v for k, v in cfg["data"].items() if k != "outliers"}
    return build(DataSettings, data, "data")


def stream_settings(cfg: dict) -> StreamSettings | None:
    """The streamed views of a run (``stream``), or None when ``data.source`` is ``stored`` (the group is checked
    either way, so a typo in it never waits for the run that uses it)."""
    stream = dict(cfg["stream"])
    sensors = build(SensorRanges, dict(stream.pop("sensors", {})), "stream.sensors")
    settings = build(StreamSettings, {**stream, "sensors": sensors}, "stream")
    return settings if cfg["data"].get("source", "stored") == "stream" else None


def train_settings(cfg: dict) -> TrainSettings:
    """Everything ``prlearn.learn.training`` needs, from the composed ``conf/train.yaml``."""
    check_types(cfg, {"seed": int, "warm_start": bool, "progress": bool, "overwrite": bool, "routing": str,
                      "init_from": str | None})
    require(cfg.get("routing", "blend") in ROUTINGS, f"routing: must be one of {ROUTINGS}, got {cfg.get('routing')!r}")
    dataset = dataset_spec(cfg)
    unknown = sorted(set(cfg["data"]["sensors"]) - {s.name for s in dataset.sensors})
    require(not unknown, f"data.sensors: {unknown} are not sensor settings of the dataset "
            f"({[s.name for s in dataset.sensors]})")
    return TrainSettings(
        dataset=dataset, outliers=outlier_spec(cfg), stream=stream_settings(cfg),
        model=ModelConfig.from_dict(cfg["model"]), recipe=Recipe.from_dict(cfg["optim"]),
        data=data_settings(cfg), trainer=cfg["trainer"], callbacks=cfg.get("callbacks") or {},
        loggers=cfg.get("logger") or {}, bins=bins_to_train(cfg), seed=cfg.get("seed", 0),
        warm_start=cfg.get("warm_start", False), warm_epochs=cfg.get("warm_epochs"),
        init_from=init_run(cfg.get("init_from"), bins_to_train(cfg)), progress=cfg.get("progress", True))


def init_run(path: str | None, bins: tuple[int, ...]) -> Path | None:
    """The run to fine-tune from (``init_from``), checked before anything is rendered: every bin to train has its
    trained network there."""
    if path is None:
        return None
    missing = [k for k in bins if not (done_path(Path(path), k).is_file() and checkpoint_path(Path(path), k).is_file())]
    require(not missing, f"init_from: {path} has no trained network of bin(s) {missing} (bin<k>/done.json and "
            "checkpoints/best.ckpt); give a trained run folder")
    return Path(path)


def eval_settings(run_cfg: dict, renders: str | Path | None = None) -> EvalSettings:
    """The evaluation of a run, from its saved ``config.yaml`` (``renders``: another datasets root)."""
    cfg = with_renders(run_cfg, renders)
    settings = dict(cfg["eval"])
    name, test_only = cfg["dataset"]["name"], {"train": 0.0, "val": 0.0, "test": 1.0}
    test = dataset_spec(cfg)
    sweep = settings.pop("sensor_sweep", None)
    if sweep is not None:
        sweep = dict(sweep)
        which = sweep.pop("nominal", test.sensors[0].name)
        set_name = check_name(sweep.pop("name", "sensors"), "eval.sensor_sweep.name", "set name")
        nominal = [s for s in test.sensors if s.name == which]
        require(nominal, f"eval.sensor_sweep.nominal: {which!r} is not one of the run's sensors")
        plan = SensorSweep(nominal[0], {p: tuple(float(v) for v in sweep.pop(p)) for p in SWEPT if p in sweep},
                           tuple(dict(c) for c in sweep.pop("combined", None) or ()))
        spec = dataset_spec(cfg, "eval.sensor_sweep", name=f"{name}_{set_name}", splits=test_only, **sweep)
        settings["sensor_sweep"] = (replace(spec, sensors=plan.sensors()), plan)
    return build(EvalSettings, {
        "test": test, "tracks": track_eval(cfg),
        "extent": dataset_spec(cfg, "eval.extent_sweep", name=f"{name}_extent", splits=test_only,
                               **settings.pop("extent_sweep")),
        "novel": dataset_spec(cfg, "eval.novelty", name=f"{name}_novel", splits=test_only, objects=[],
                              catalog_path="novel", **settings.pop("novelty")),
        "sensors": tuple(cfg["data"]["sensors"]), **settings}, "eval")


def track_eval(run_cfg: dict) -> TrackEval | None:
    """The track evaluation of a run (the ``tracks`` group; a run config without one gets its defaults), or None
    when ``tracks.enabled`` is false: ``<name>_tracks`` of the run's objects (validation and test tracks) and
    ``<name>_novel_tracks`` of the held-out objects (``tracks.name`` replaces ``tracks``), test-only, each
    rendered like the run's dataset."""
    config = track_config(run_cfg)
    if not config.enabled:
        return None
    name, val = run_cfg["dataset"]["name"], config.val_fraction
    known = track_spec(run_cfg, config, name=f"{name}_{config.name}", splits={"train": 0.0, "val": val, "test": 1 - val},
                       images_per_object_per_bin=config.tracks_per_object_per_bin, seed=config.seed)
    novel = track_spec(run_cfg, config, name=f"{name}_novel_{config.name}",
                       splits={"train": 0.0, "val": 0.0, "test": 1.0}, objects=[], catalog_path="novel",
                       images_per_object_per_bin=config.novel_tracks_per_object_per_bin, seed=config.novel_seed)
    return TrackEval(known, novel, config)


def track_config(run_cfg: dict, changes: dict | None = None) -> TrackEvalConfig:
    """A run's ``tracks`` group (missing keys: their defaults), with ``changes`` replacing some of its keys."""
    return build(TrackEvalConfig, {**dict(run_cfg.get("tracks") or {}), **(changes or {})}, "tracks")


def track_spec(run_cfg: dict, config: TrackEvalConfig, **fields) -> DatasetSpec:
    """A track set rendered like the run's dataset (``fields``: the dataset fields that differ, e.g. its name,
    splits, objects, catalog and seed), its tracks sampled as ``config`` says."""
    sampling = build(TrackSampling, {k: getattr(config, k) for k in defaults_of(TrackSampling())}, "tracks")
    return build(DatasetSpec, {**_fields(dataset_spec(run_cfg, "tracks", **fields)), "tracks": sampling}, "tracks")


def _fields(spec: DatasetSpec) -> dict:
    return {f: getattr(spec, f) for f in field_types(DatasetSpec)}
