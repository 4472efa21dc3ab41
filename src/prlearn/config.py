"""From composed Hydra configs (as plain dicts) to the library's validated dataclasses.

Scripts call ``OmegaConf.to_container(cfg, resolve=True)`` and hand the result here; no
DictConfig travels further into the library. Unknown keys are errors, so a typo in an
override fails before any work starts.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from prlearn.errors import PrlearnError, require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import PhaseBin
from prlearn.render.sensor import SensorModel
from prlearn.render.spec import SPLITS, DatasetSpec


def build(cls, values: dict, where: str):
    """``cls(**values)`` for a dataclass, with a one-line error naming any unknown or mistyped key.

    YAML lists become tuples: the library's dataclasses are frozen and hold tuples.
    """
    require(isinstance(values, dict), f"{where}: must be a mapping")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    require(not unknown, f"{where}: unknown key(s) {unknown}; known: {sorted(known)}")
    try:
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
    except TypeError as exc:
        raise PrlearnError(f"{where}: {exc}") from None


def _pair(values, where: str) -> tuple[float, float]:
    require(isinstance(values, (list, tuple)) and len(values) == 2, f"{where}: must be [min, max]")
    try:
        return float(values[0]), float(values[1])
    except (TypeError, ValueError):
        raise PrlearnError(f"{where}: must be two numbers, got {values}") from None


def bins_from_config(raw: list) -> tuple[PhaseBin, ...]:
    """Phase bins from a list of {train_deg: [lo, hi], operational_deg: [lo, hi]} (index = position)."""
    require(isinstance(raw, list) and raw, "bins: must be a non-empty list")
    return tuple(PhaseBin(i, _pair(b.get("train_deg"), f"bins[{i}].train_deg"),
                          _pair(b.get("operational_deg"), f"bins[{i}].operational_deg"))
                 for i, b in enumerate(raw))


def dataset_spec(cfg: dict, **overrides) -> DatasetSpec:
    """The DatasetSpec of a composed render config (groups: paths, camera, bins, sensor, catalog, dataset, render).

    ``overrides`` replace ``dataset.*`` keys (``catalog_path`` replaces ``catalog.path``), so
    one config names several related datasets (a test-only sweep, the novel objects).
    """
    catalog_path = overrides.pop("catalog_path", cfg.get("catalog", {}).get("path"))
    ds = {**dict(cfg["dataset"]), **overrides}
    render = dict(cfg["render"])
    splits = ds.pop("splits", {"train": 0.7, "val": 0.15, "test": 0.15})
    require(isinstance(splits, dict) and set(splits) == set(SPLITS),
            f"dataset.splits: must give fractions for exactly {SPLITS}")
    sensors = cfg["sensor"]
    require(isinstance(sensors, dict) and sensors, "sensor: must map sensor names to settings")
    values = {
        "name": str(ds.pop("name")),
        "root": Path(cfg["paths"]["renders"]),
        "objects": tuple(ds.pop("objects", None) or ()),
        "catalog_path": catalog_path,
        "images_per_object_per_bin": ds.pop("images_per_object_per_bin"),
        "split_fractions": tuple(float(splits[s]) for s in SPLITS),
        "bins": bins_from_config(cfg["bins"]),
        "extent_px": _pair(ds.pop("extent_px"), "dataset.extent_px"),
        "max_offset_px": float(ds.pop("max_offset_px", 4.0)),
        "camera": build(PinholeCamera, dict(cfg["camera"]), "camera"),
        "sensors": tuple(build(SensorModel, {"name": k, **v}, f"sensor.{k}") for k, v in sensors.items()),
        "seed": int(ds.pop("seed", 0)),
        "spp": int(render.pop("spp", 16)),
        "variant": str(render.pop("variant", "auto")),
        "batch_size": int(render.pop("batch_size", 128)),
    }
    require(not ds, f"dataset: unknown key(s) {sorted(ds)}")
    require(not render, f"render: unknown key(s) {sorted(render)}")
    require(isinstance(values["images_per_object_per_bin"], int),
            "dataset.images_per_object_per_bin: must be an integer")
    return DatasetSpec(**values)
