"""Repeatability curves in the layout of the seed's Fig. 3: median over meshes and trials versus noise level."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from prlearn.viz.figure import save_figure

EXPERIMENT_LABELS = {"signal": "noise on the mean-curvature signal (x its std)",
                     "vertex": "noise on the vertex positions (x mean edge)"}
METRIC_LABELS = {"median_relative": "relative repeatability", "median_scale": "scale repeatability"}


def plot_repeatability(table: list[dict], path: Path, title: str) -> Path:
    """Rows: experiments; columns: relative and scale repeatability; one line per detector."""
    experiments = [e for e in ("signal", "vertex") if any(r["experiment"] == e for r in table)]
    detectors = sorted({r["detector"] for r in table})
    colours = {d: plt.get_cmap("tab10")(i % 10) for i, d in enumerate(detectors)}
    fig, axes = plt.subplots(len(experiments), 2, figsize=(10, 3.6 * len(experiments)), squeeze=False)
    for row, experiment in zip(axes, experiments):
        for ax, metric in zip(row, METRIC_LABELS):
            for detector in detectors:
                sel = sorted((r for r in table if r["experiment"] == experiment and r["detector"] == detector),
                             key=lambda r: r["level"])
                if sel:
                    ax.plot([r["level"] for r in sel], [r[metric] for r in sel], "o-", ms=4, label=detector,
                            color=colours[detector])
            ax.set_xlabel(EXPERIMENT_LABELS[experiment])
            ax.set_ylabel(METRIC_LABELS[metric])
            ax.set_ylim(0, 1.02)
            ax.grid(alpha=0.3)
    for row in axes:
        row[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
