"""A bin's ``metrics.csv`` that a resumed fit continues instead of starting over.

Lightning's ``CSVLogger`` deletes an existing ``metrics.csv`` when it starts, so a resumed
run would keep only the epochs after the interruption. :class:`MetricsCSVLogger` keeps the
rows already written and drops, on the first new row, every old row at or after its step:
those were logged after the checkpoint the fit resumed from and are about to be logged
again. The file is rewritten whole and atomically on every flush (a bin's log is a few
hundred rows), so a kill never leaves it truncated.
"""

from __future__ import annotations

import csv
import io
from argparse import Namespace
from pathlib import Path
from typing import Any

import yaml
from lightning.pytorch.loggers import Logger
from lightning.pytorch.utilities import rank_zero_only

from prlearn.files import atomic_write_text

METRICS_FILE = "metrics.csv"


def _plain(value: Any) -> Any:
    """A logged value as a Python number (tensors and numpy scalars have ``item``)."""
    return value.item() if hasattr(value, "item") else value


class MetricsCSVLogger(Logger):
    """Metrics of one fit as CSV rows (``step``, then the metric names in sorted order) in ``save_dir/name/version``.

    Rows of an earlier, interrupted fit in the same folder are kept up to the step where the
    new fit starts logging (see the module docstring). ``hparams.yaml`` beside it holds the
    module's hyper-parameters, as ``CSVLogger`` writes them.
    """

    def __init__(self, save_dir: str | Path, name: str = "logs", version: str = "") -> None:
        super().__init__()
        self._save_dir, self._name, self._version = str(save_dir), name, version
        self._rows: list[dict] | None = None  # None until the first log: then the earlier fit's rows are read
        self._first_step: int | None = None

    @property
    def name(self) -> str:
        return self._name

    @property
    def version(self) -> str:
        return self._version

    @property
    def save_dir(self) -> str:
        return self._save_dir

    @property
    def log_dir(self) -> str:
        return str(Path(self._save_dir, self._name, self._version))

    @property
    def metrics_path(self) -> Path:
        return Path(self.log_dir) / METRICS_FILE

    @rank_zero_only
    def log_hyperparams(self, params: dict | Namespace, *args, **kwargs) -> None:
        params = vars(params) if isinstance(params, Namespace) else dict(params)
        atomic_write_text(Path(self.log_dir) / "hparams.yaml", yaml.safe_dump(_yaml_safe(params), sort_keys=False))

    @rank_zero_only
    def log_metrics(self, metrics: dict[str, float], step: int | None = None) -> None:
        if self._rows is None:
            self._rows = self._earlier_rows()
        step = len(self._rows) if step is None else int(step)
        if self._first_step is None:
            self._first_step = step
            self._rows = [r for r in self._rows if int(r["step"]) < step]
        self._rows.append({"step": step, **{k: _plain(v) for k, v in metrics.items()}})

    def _earlier_rows(self) -> list[dict]:
        if not self.metrics_path.is_file():
            return []
        with open(self.metrics_path, newline="") as f:
            return [{k: v for k, v in row.items() if v != ""} for row in csv.DictReader(f)]

    @rank_zero_only
    def save(self) -> None:
        if not self._rows:
            return
        names = sorted({k for r in self._rows for k in r} - {"step"})
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=["step", *names], lineterminator="\n")
        writer.writeheader()
        writer.writerows(self._rows)
        atomic_write_text(self.metrics_path, buf.getvalue())

    @rank_zero_only
    def finalize(self, status: str) -> None:
        self.save()


def _yaml_safe(value: Any) -> Any:
    """Hyper-parameters as YAML-safe values (containers recursed, other objects by their ``repr``)."""
    if isinstance(value, dict):
        return {str(k): _yaml_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_yaml_safe(v) for v in value]
    return value if value is None or isinstance(value, (bool, int, float, str)) else repr(value)
