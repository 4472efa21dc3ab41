"""Pose-error plots in the seed's style (seed 001, Figs. 4-5): moving average over a band from moving min to max."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from prlearn.viz.figure import save_figure

SERIES = (("err_x", "X error (m)"), ("err_y", "Y error (m)"), ("err_z", "Z error (m)"), ("angle_deg", "angle (deg)"))


def moving(values: np.ndarray, window: int, fn) -> np.ndarray:
    """``fn`` (mean, min, max) over a centred window of tracked (finite) values; NaN where none."""
    out = np.full(len(values), np.nan)
    half = window // 2
    for i in range(len(values)):
        chunk = values[max(0, i - half):i + half + 1]
        chunk = chunk[np.isfinite(chunk)]
        if len(chunk):
            out[i] = fn(chunk)
    return out


def plot_errors(rows: list[dict], x_key: str, x_label: str, path: Path, title: str, window: int = 20) -> Path:
    """Four rows (X, Y, Z position error and angular error) against ``x_key`` (range or azimuth)."""
    x = np.array([r[x_key] for r in rows])
    fig, axes = plt.subplots(4, 1, figsize=(7, 8), sharex=True)
    for ax, (key, label) in zip(axes, SERIES):
        y = np.array([r[key] for r in rows], dtype=float)
        colour = "tab:blue" if key == "angle_deg" else "darkred"
        ax.fill_between(x, moving(y, window, np.min), moving(y, window, np.max), color="0.8", edgecolor="k", lw=0.5)
        ax.plot(x, moving(y, window, np.mean), color=colour, lw=1.5)
        lost = np.array([r["lost"] for r in rows])
        if lost.any():
            ax.plot(x[lost], np.zeros(lost.sum()), "kx", ms=4, label="lost")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel(x_label)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
