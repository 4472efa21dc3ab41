"""The composition root's half of configuration: config-group defaults from the dataclasses, and the
composed Hydra config (a plain dict) turned into the library's typed objects.

Registration: importing this module stores in Hydra's ConfigStore one node per config group
whose schema is a dataclass (``camera/default``, ``sensor/default``, ``bins/seed``,
``dataset/default``, ``render/default``, ``model/five_conv``, ``optim/default``,
``stream/default``, ``tracks/default``), made from the
dataclass defaults (:func:`prlearn.schema.defaults_of`): a default is written once, in the
dataclass, and ``conf/`` holds only what differs (experiments, other options). Hydra's
struct mode refuses an unknown override; :func:`prlearn.schema.build` gives a one-line error
for a mistyped value.

Building: the functions below take the composed tree and return frozen dataclasses; they are
called by the task functions of ``prlearn.tasks`` only, so nothing below them reads the tree.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from hydra.core.config_store import ConfigStore

from prlearn.errors import require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import SEED_BINS, bins_from_config, pair_from_config
from prlearn.learn.evaluation import EvalSettings
from prlearn.learn.model import ModelConfig
from prlearn.learn.module import Recipe
from prlearn.learn.recognizer import ROUTINGS
from prlearn.learn.robustness import SWEPT, SensorSweep
from prlearn.learn.stream import StreamSettings
from prlearn.learn.track_evaluation import TrackEval, TrackEvalConfig
from prlearn.learn.training import DataSettings, TrainSettings
from prlearn.render.sensor import DEFAULT_SENSORS, SensorModel, SensorRanges
from prlearn.render.spec import SPLITS, DatasetSpec
from prlearn.render.tracks import TrackSampling
from prlearn.schema import build, check_types, conforms, defaults_of, describe, field_types

#: ``dataset`` group keys and the DatasetSpec fields they set (``splits`` sets ``split_fractions``).
DATASET_KEYS = ("name", "objects", "images_per_object_per_bin", "extent_px", "max_offset_px", "seed")
#: ``render`` group keys: how the images are computed (DatasetSpec fields of the same names).
RENDER_KEYS = ("variant", "spp", "batch_size")


def group_defaults() -> dict[tuple[str, str], object]:
    """(group, option) -> the node registered for it, from the schema dataclasses' defaults."""
    spec = DatasetSpec()
    dataset = {k: defaults_of(spec)[k] for k in DATASET_KEYS}
    dataset["splits"] = dict(zip(SPLITS, spec.split_fractions))
    return {
        ("camera", "default"): defaults_of(PinholeCamera()),
        ("sensor", "default"): {s.name: defaults_of(s, drop=("name",)) for s in DEFAULT_SENSORS},
        ("bins", "seed"): [defaults_of(b, drop=("index",)) for b in SEED_BINS],
        ("dataset", "default"): dataset,
        ("render", "default"): {k: defaults_of(spec)[k] for k in RENDER_KEYS},
        ("model", "five_conv"): defaults_of(ModelConfig()),
        ("optim", "default"): defaults_of(Recipe()),
        ("stream", "default"): defaults_of(StreamSettings()),
        ("tracks", "default"): defaults_of(TrackEvalConfig()),
    }


def schema_defaults() -> dict[str, dict]:
    """The schema dataclasses' defaults as a run config nests them ({group: node}), for the mapping groups."""
    return {group: node for (group, _), node in group_defaults().items() if isinstance(node, dict)}


def register_group_defaults() -> None:
    store = ConfigStore.instance()
    for (group, name), node in group_defaults().items():
        store.store(group=group, name=name, node=node)


register_group_defaults()


def dataset_spec(cfg: dict, where: str = "dataset", **overrides) -> DatasetSpec:
    """The DatasetSpec of a composed config (groups: paths, camera, bins, sensor, catalog, dataset, render).

    ``overrides`` replace ``dataset.*`` keys (``catalog_path`` replaces ``catalog.path``), so
    one config names several related datasets (a test-only sweep, the novel objects);
    ``where`` is the config node the overrides come from, for error messages.
    """
    for group in ("dataset", "render", "camera", "sensor", "paths"):
        require(isinstance(cfg.get(group), dict), f"{group}: missing config group (choose one, e.g. {group}=default)")
    catalog_path = overrides.pop("catalog_path", (cfg.get("catalog") or {}).get("path"))
    ds = {**dict(cfg["dataset"]), **overrides}
    render = dict(cfg["render"])
    unknown = sorted(set(ds) - set(DATASET_KEYS) - {"splits"})
    require(not unknown, f"dataset: unknown key(s) {unknown}")
    unknown = sorted(set(render) - set(RENDER_KEYS))
    require(not unknown, f"render: unknown key(s) {unknown}")
    splits = ds.pop("splits", None)
    require(isinstance(splits, dict) and set(splits) == set(SPLITS),
            f"dataset.splits: must give fractions for exactly {SPLITS}")
    sensors = cfg["sensor"]
    require(isinstance(sensors, dict) and sensors, "sensor: must map sensor names to settings")
    checked = ({f"dataset.{k}": ds[k] for k in DATASET_KEYS if k in ds} | {f"{where}.{k}": v for k, v in overrides.items()}
               | {f"render.{k}": render[k] for k in render})
    checked |= {f"dataset.splits.{k}": v for k, v in splits.items()}
    values = {
        "name": str(ds["name"]),
        "images_per_object_per_bin": ds["images_per_object_per_bin"],
        "max_offset_px": ds["max_offset_px"],
        "seed": ds["seed"],
        "spp": render["spp"],
        "variant": render["variant"],
        "batch_size": render["batch_size"],
        "objects": tuple(ds.get("objects") or ()),
        "root": Path(cfg["paths"]["renders"]),
        "catalog_path": catalog_path,
        "split_fractions": tuple(splits[s] for s in SPLITS),
        "bins": bins_from_config(cfg.get("bins")),
        "extent_px": pair_from_config(ds["extent_px"], "dataset.extent_px"),
        "camera": build(PinholeCamera, dict(cfg["camera"]), "camera"),
        "sensors": tuple(build(SensorModel, {"name": k, **v}, f"sensor.{k}") for k, v in sensors.items()),
    }
    hints = field_types(DatasetSpec)
    for key in CHECKED_FIELDS:  # checked here, to name the config key a bad value came from
        require(conforms(values[key], hints[key]), f"{_field_name(key, checked)}: must be {describe(hints[key])}, "
                f"got {values[key]!r}")
    return build(DatasetSpec, values, "dataset")


#: The DatasetSpec fields set straight from config values (their annotations say what they must be).
CHECKED_FIELDS = ("images_per_object_per_bin", "max_offset_px", "seed", "spp", "variant", "batch_size", "objects",
                  "split_fractions")


def _field_name(key: str, checked: dict) -> str:
    """The config key a DatasetSpec field came from (``split_fractions``: the splits)."""
    if key == "split_fractions":
        return "dataset.splits"
    return next((name for name in reversed(checked) if name.endswith(f".{key}")), key)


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
    check_types(cfg, {"seed": int, "warm_start": bool, "progress": bool, "overwrite": bool, "routing": str})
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
        warm_start=cfg.get("warm_start", False), warm_epochs=cfg.get("warm_epochs"), progress=cfg.get("progress", True))


def with_renders(cfg: dict, renders: str | Path | None) -> dict:
    """``cfg`` with its datasets under ``renders`` (``paths.renders``); unchanged for None."""
    return cfg if renders is None else {**cfg, "paths": {**cfg["paths"], "renders": str(renders)}}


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
        nominal = [s for s in test.sensors if s.name == which]
        require(nominal, f"eval.sensor_sweep.nominal: {which!r} is not one of the run's sensors")
        plan = SensorSweep(nominal[0], {p: tuple(float(v) for v in sweep.pop(p)) for p in SWEPT if p in sweep},
                           tuple(dict(c) for c in sweep.pop("combined", None) or ()))
        spec = dataset_spec(cfg, "eval.sensor_sweep", name=f"{name}_sensors", splits=test_only, **sweep)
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
    config = build(TrackEvalConfig, dict(run_cfg.get("tracks") or {}), "tracks")  # missing keys: their defaults
    if not config.enabled:
        return None
    sampling = build(TrackSampling, {k: getattr(config, k) for k in defaults_of(TrackSampling())}, "tracks")
    name, val = run_cfg["dataset"]["name"], config.val_fraction
    known = dataset_spec(run_cfg, "tracks", name=f"{name}_{config.name}", splits={"train": 0.0, "val": val, "test": 1 - val},
                         images_per_object_per_bin=config.tracks_per_object_per_bin, seed=config.seed)
    novel = dataset_spec(run_cfg, "tracks", name=f"{name}_novel_{config.name}", splits={"train": 0.0, "val": 0.0, "test": 1.0},
                         objects=[], catalog_path="novel", images_per_object_per_bin=config.novel_tracks_per_object_per_bin,
                         seed=config.novel_seed)
    return TrackEval(build(DatasetSpec, {**_fields(known), "tracks": sampling}, "tracks"),
                     build(DatasetSpec, {**_fields(novel), "tracks": sampling}, "tracks"), config)


def _fields(spec: DatasetSpec) -> dict:
    return {f: getattr(spec, f) for f in field_types(DatasetSpec)}
