"""The material names a catalog object may use; ``prlearn.render.materials`` renders each as a BSDF.

The names live here, in the catalog layer, so that a user catalog is checked when it is read
(with the entry named in the error), not when its first view is rendered.
"""

from __future__ import annotations

from prlearn.errors import require

MATERIAL_NAMES = ("mli_foil", "solar_cell", "white_paint", "black_paint", "dish", "metal", "lambert", "regolith",
                  "black")
#: The material of a user object whose entry names none.
DEFAULT_MATERIAL = {"satellite": "white_paint", "asteroid": "regolith"}


def check_material(material, where: str) -> str:
    """``material`` as a string if it is a known material name, else a one-line error naming ``where``."""
    require(isinstance(material, str) and material in MATERIAL_NAMES,
            f"{where}: unknown {material!r}; known: {list(MATERIAL_NAMES)}")
    return material
