"""The 14 built-in objects (7 satellites from parts, 7 asteroids from base shapes + noise) and user meshes."""

from prlearn.catalog.objects import BUILTIN_NAMES, NOVEL_NAMES, CatalogObject, load_catalog, select_objects

__all__ = ["BUILTIN_NAMES", "NOVEL_NAMES", "CatalogObject", "load_catalog", "select_objects"]
