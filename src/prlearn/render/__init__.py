"""Mitsuba scenes, the Lommel-Seeliger BSDF, batched views, the sensor model, the dataset writer and reader.

Names are loaded on first use (PEP 562), so ``prlearn.render.store``, ``.spec`` and ``.sensor``
import without Mitsuba or Dr.Jit; ``render_dataset`` and the renderer load them.
"""

import importlib

_WHERE = {
    "DatasetSpec": "spec", "SensorModel": "sensor", "StoredDataset": "store", "to_unit": "store",
    "MANIFEST_COLUMNS": "dataset", "ensure_dataset": "dataset", "image_seed": "dataset",
    "render_dataset": "dataset", "sensor_rng": "sensor", "resolve_variant": "variant", "use_variant": "variant",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module 'prlearn.render' has no attribute {name!r}")
    return getattr(importlib.import_module(f"prlearn.render.{_WHERE[name]}"), name)
