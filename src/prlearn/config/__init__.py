"""The composition root's configuration: config-group defaults from the dataclasses, and the composed
Hydra config (a plain dict) turned into the library's typed objects. This module holds what every
rendering task needs (camera, sensors, bins, datasets); :mod:`prlearn.config.learning` holds the
groups and settings of training and evaluation, so a task that only renders or measures never
imports the learning layer (PyTorch Lightning and its metrics: seconds of start-up).

Registration: importing this module stores in Hydra's ConfigStore one node per config group
whose schema is a dataclass (``camera/default``, ``sensor/default``, ``bins/seed``,
``dataset/default``, ``render/default``; :mod:`prlearn.config.learning` adds ``model/five_conv``,
``optim/default``, ``stream/default``, ``tracks/default``), made from the
dataclass defaults (:func:`prlearn.schema.defaults_of`): a default is written once, in the
dataclass, and ``conf/`` holds only what differs (experiments, other options). Hydra's
struct mode refuses an unknown override; :func:`prlearn.schema.build` gives a one-line error
for a mistyped value.

Building: the functions below take the composed tree and return frozen dataclasses; they are
called by the task functions of ``prlearn.tasks`` only, so nothing below them reads the tree.
"""

from __future__ import annotations

from pathlib import Path

from hydra.core.config_store import ConfigStore

from prlearn.errors import require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import SEED_BINS, bins_from_config, pair_from_config
from prlearn.render.sensor import DEFAULT_SENSORS, SensorModel
from prlearn.render.spec import SPLITS, DatasetSpec
from prlearn.schema import build, conforms, defaults_of, describe, field_types

#: ``dataset`` group keys and the DatasetSpec fields they set (``splits`` sets ``split_fractions``).
DATASET_KEYS = ("name", "objects", "images_per_object_per_bin", "extent_px", "max_offset_px", "seed")
#: ``render`` group keys: how the images are computed (DatasetSpec fields of the same names).
RENDER_KEYS = ("variant", "spp", "batch_size")


def group_defaults() -> dict[tuple[str, str], object]:
    """(group, option) -> the node registered for it, from the schema dataclasses' defaults (the dataset half)."""
    spec = DatasetSpec()
    dataset = {k: defaults_of(spec)[k] for k in DATASET_KEYS}
    dataset["splits"] = dict(zip(SPLITS, spec.split_fractions))
    return {
        ("camera", "default"): defaults_of(PinholeCamera()),
        ("sensor", "default"): {s.name: defaults_of(s, drop=("name",)) for s in DEFAULT_SENSORS},
        ("bins", "seed"): [defaults_of(b, drop=("index",)) for b in SEED_BINS],
        ("dataset", "default"): dataset,
        ("render", "default"): {k: defaults_of(spec)[k] for k in RENDER_KEYS},
    }


def register_group_defaults(groups: dict[tuple[str, str], object]) -> None:
    """Store each (group, option) -> node of ``groups`` in Hydra's ConfigStore."""
    store = ConfigStore.instance()
    for (group, name), node in groups.items():
        store.store(group=group, name=name, node=node)


register_group_defaults(group_defaults())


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


def with_renders(cfg: dict, renders: str | Path | None) -> dict:
    """``cfg`` with its datasets under ``renders`` (``paths.renders``); unchanged for None."""
    return cfg if renders is None else {**cfg, "paths": {**cfg["paths"], "renders": str(renders)}}
