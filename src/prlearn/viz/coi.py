"""Figures of the centre-of-intensity bias: sphere curves, perspective error, primitives, catalog study."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from prlearn.coi import LAWS, centroid_offset, lunar_lambert, orthographic_error
from prlearn.viz.figure import save_figure

LAW_LABELS = {"uniform": "uniform (flat silhouette)", "lambert": "Lambert", "lommel_seeliger": "Lommel-Seeliger"}
METHOD_STYLE = {"raw": ("raw COI", "0.4"), "sphere": ("sphere-corrected", "tab:blue"),
                "object_curve": ("per-object, attitude unknown", "tab:orange"),
                "object_attitude": ("per-object, attitude known", "tab:green")}


def plot_sphere_offsets(path: Path, checks=()) -> Path:
    """Offset / apparent radius versus phase for each law and lunar-Lambert, with rendered check points."""
    g = np.radians(np.linspace(0.0, 179.5, 360))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for law in LAWS:
        ax.plot(np.degrees(g), centroid_offset(g, law), label=LAW_LABELS[law])
    ax.plot(np.degrees(g), centroid_offset(g, lunar_lambert(0.5)), "--", label="lunar-Lambert, L = 0.5")
    for check in checks:
        ax.plot(check.phase_deg, check.rendered, "kx", ms=7)
    if checks:
        ax.plot([], [], "kx", label="Mitsuba render (sphere, d/R = 1000)")
    ax.set_xlabel("phase angle (deg)")
    ax.set_ylabel("COI offset / apparent radius (toward the sun)")
    ax.set_xlim(0, 180)
    ax.set_ylim(0, 0.95)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Sphere COI bias, orthographic closed forms")
    return save_figure(fig, path)


def plot_perspective_error(path: Path, law: str = "lambert", phases_deg=(30.0, 60.0, 90.0, 120.0)) -> Path:
    """|orthographic - exact| offset (apparent radii) versus R/d, log-log, per phase angle."""
    ratio = np.logspace(-4, -0.5, 15)
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    for p in phases_deg:
        err = np.abs(orthographic_error(np.radians(p), 1.0 / ratio, law))
        ax.loglog(ratio, err, "o-", ms=3, label=f"{p:g} deg")
    ax.set_xlabel("R / d (radius over range)")
    ax.set_ylabel("|orthographic - perspective| (apparent radii)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, title="phase")
    ax.set_title(f"Error of the orthographic closed form ({LAW_LABELS[law]})")
    return save_figure(fig, path)


def plot_primitive_offsets(tables: dict, path: Path) -> Path:
    """Attitude-mean along-sun offset with its 10-90 % band versus phase, one panel per law.

    ``tables`` maps (primitive label, law) to a single-law :class:`~prlearn.coi.OffsetTable`.
    """
    laws = sorted({law for _, law in tables}, key=LAWS.index)
    fig, axes = plt.subplots(1, len(laws), figsize=(4.2 * len(laws), 3.8), sharey=True, squeeze=False)
    for ax, law in zip(axes[0], laws):
        g = np.radians(np.linspace(0.0, 175.0, 100))
        ax.plot(np.degrees(g), centroid_offset(g, law), "k:", label="unit sphere")
        for (name, table_law), table in tables.items():
            if table_law != law:
                continue
            s = table.attitude_statistics()
            deg = np.degrees(table.phases_rad)
            line, = ax.plot(deg, s["mean_along"], label=name)
            ax.fill_between(deg, s["p10_along"], s["p90_along"], color=line.get_color(), alpha=0.15)
        ax.set_title(LAW_LABELS[law])
        ax.set_xlabel("phase angle (deg)")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("along-sun COI offset (length units)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Primitives over random attitudes: mean and 10-90 % band", fontsize=10)
    return save_figure(fig, path)


def plot_study(rows: list[dict], group: str, path: Path, title: str, urad_per_px: float) -> Path:
    """Mean bearing error (px and urad) per label of ``group`` and method, one panel per object kind."""
    sel = [r for r in rows if r["group"] == group]
    kinds = sorted({r["label"].split(" ")[0] for r in sel})
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.2 * len(kinds), 3.8), squeeze=False)
    for ax, kind in zip(axes[0], kinds):
        labels = sorted({r["label"] for r in sel if r["label"].startswith(kind)},
                        key=lambda s: float(s.split(" ")[-1].split("-")[0]))
        x = np.arange(len(labels))
        for method, (name, colour) in METHOD_STYLE.items():
            values = [next(r["mean_px"] for r in sel if r["label"] == lab and r["method"] == method) for lab in labels]
            ax.plot(x, values, "o-", color=colour, label=name)
        ax.set_xticks(x, [lab[len(kind) + 1:] for lab in labels])
        ax.set_title(f"{kind}s")
        ax.set_ylabel(f"mean bearing error (px; 1 px = {urad_per_px:.0f} urad)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
