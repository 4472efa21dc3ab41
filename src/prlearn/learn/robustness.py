"""Accuracy versus the camera: the sensor sweep of ``scripts/evaluate.py`` (``RUN/eval/report.json: sensor_sweep``).

A test-only dataset (its own seed, the run's camera, bins, extents and objects) is rendered
once and passed through many sensor settings (one folder each, ``prlearn.render.sensor``):
each swept parameter (PSF width, read noise, exposure level) varied alone around the
nominal sensor, plus combined off-nominal settings. A recogniser that learned one camera
loses accuracy away from it; one trained on randomised sensors should not, inside the
training ranges.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from prlearn.errors import require
from prlearn.learn import metrics
from prlearn.render.sensor import SensorModel

#: The parameters a sweep may vary (``SensorModel`` fields).
SWEPT = ("psf_sigma_px", "read_noise_e", "peak_fraction")


@dataclass(frozen=True)
class SensorSweep:
    """Which sensors the sweep renders: ``values`` per swept parameter around ``nominal``, and ``combined``
    settings (each a mapping of parameters to values, applied together to ``nominal``)."""

    nominal: SensorModel
    values: dict[str, tuple[float, ...]]
    combined: tuple[dict[str, float], ...] = ()

    def __post_init__(self) -> None:
        unknown = sorted(set(self.values) - set(SWEPT))
        require(not unknown, f"eval.sensor_sweep: cannot sweep {unknown}; sweepable: {list(SWEPT)}")
        for setting in self.combined:
            bad = sorted(set(setting) - set(SWEPT))
            require(not bad, f"eval.sensor_sweep.combined: cannot set {bad}; settable: {list(SWEPT)}")

    def sensors(self) -> tuple[SensorModel, ...]:
        """Every sensor of the sweep, named ``<parameter>_<value>`` (``.`` as ``p``) or ``combined_<k>``."""
        out = {}
        for name, values in self.values.items():
            for v in values:
                label = f"{name}_{v:g}".replace(".", "p").replace("-", "m")
                out[label] = replace(self.nominal, name=label, **{name: float(v)})
        for k, setting in enumerate(self.combined):
            label = f"combined_{k}"
            out[label] = replace(self.nominal, name=label, **{p: float(v) for p, v in setting.items()})
        return tuple(out.values())


def sweep_table(sweep: SensorSweep, correct: dict[str, np.ndarray], bins: dict[str, np.ndarray],
                large: dict[str, np.ndarray]) -> list[dict]:
    """Rows (parameter, value, bin, accuracy, accuracy at >= the large extent, count) per swept sensor and bin.

    ``correct`` / ``bins`` / ``large``: per sensor name, whether each test image was recognised,
    its bin, and whether its extent is at least the report's large-extent threshold.
    """
    rows = []
    for sensor in sweep.sensors():
        changed = [p for p in SWEPT if getattr(sensor, p) != getattr(sweep.nominal, p)]
        parameter = "combined" if sensor.name.startswith("combined") else (changed[0] if changed else "nominal")
        value = getattr(sensor, parameter) if parameter in SWEPT else None
        c, b, big = correct[sensor.name], bins[sensor.name], large[sensor.name]
        for k in [None, *np.unique(b).tolist()]:
            sel = np.ones_like(c, dtype=bool) if k is None else b == k
            rows.append({"sensor": sensor.name, "parameter": parameter, "value": value,
                         "psf_sigma_px": sensor.psf_sigma_px, "read_noise_e": sensor.read_noise_e,
                         "peak_fraction": sensor.peak_fraction, "bin": "all" if k is None else int(k),
                         "accuracy": float(c[sel].mean()), "accuracy_large": metrics.accuracy(c, sel & big),
                         "count": int(sel.sum())})
    return rows
