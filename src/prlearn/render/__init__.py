"""Mitsuba scenes, the Lommel-Seeliger BSDF, batched views, the sensor model and the dataset writer."""

from prlearn.render.dataset import MANIFEST_COLUMNS, ensure_dataset, image_seed, render_dataset, sensor_rng
from prlearn.render.sensor import SensorModel
from prlearn.render.spec import DatasetSpec
from prlearn.render.variant import resolve_variant, use_variant

__all__ = ["DatasetSpec", "MANIFEST_COLUMNS", "SensorModel", "ensure_dataset", "image_seed", "render_dataset",
           "resolve_variant", "sensor_rng", "use_variant"]
