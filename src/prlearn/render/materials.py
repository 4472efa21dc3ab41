"""Material names used by the catalog, and the Mitsuba BSDF each renders as.

Satellite parts use Mitsuba built-ins; asteroids (``regolith``) use the Lommel-Seeliger
plugin. Reflectances are grey: the camera is monochrome. Values are typical, not measured:
MLI foil is a rough gold conductor, solar cells a dark rough dielectric coating over blue-
black, white paint and dish surfaces diffuse.
"""

from __future__ import annotations

from prlearn.catalog.materials import MATERIAL_NAMES, check_material

MATERIALS: dict[str, dict] = {
    "mli_foil": {"type": "roughconductor", "material": "Au", "distribution": "ggx", "alpha": 0.35},
    "solar_cell": {"type": "roughplastic", "distribution": "ggx", "alpha": 0.15,
                   "diffuse_reflectance": {"type": "rgb", "value": [0.05, 0.06, 0.12]}},
    "white_paint": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}},
    "black_paint": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.08, 0.08, 0.08]}},
    "dish": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.7, 0.7, 0.7]}},
    "metal": {"type": "roughconductor", "material": "Al", "distribution": "ggx", "alpha": 0.4},
    "lambert": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.5, 0.5, 0.5]}},
    "regolith": {"type": "lommel_seeliger", "albedo": 0.5},
    "black": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}},
}


assert tuple(MATERIALS) == MATERIAL_NAMES, "every catalog material name renders as exactly one BSDF"


def bsdf_dict(material: str) -> dict:
    """Mitsuba dict of the BSDF for a catalog material name."""
    return dict(MATERIALS[check_material(material, "material")])
