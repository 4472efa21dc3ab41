"""Shape-from-silhouette accuracy figures: median IoU versus number of views, per extent and object kind."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from prlearn.viz.figure import save_figure


def plot_iou_vs_views(rows: list[dict], path: Path, median_by) -> Path:
    """One panel per object kind; a line per method x extent (median over the kind's objects)."""
    kinds = sorted({r["kind"] for r in rows})
    methods = sorted({r["method"] for r in rows})
    extents = sorted({r["extent_px"] for r in rows})
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.5 * len(kinds), 4), squeeze=False, sharey=True)
    for ax, kind in zip(axes[0], kinds):
        for method in methods:
            for extent in extents:
                views, iou = median_by(rows, kind, method, extent)
                ax.plot(views, iou, "o-" if method == "sphere" else "s--", ms=4,
                        label=f"{method}, {extent:g} px")
        ax.set_xscale("log")
        ax.set_xlabel("number of silhouettes")
        ax.set_title(f"{kind}s")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3, which="both")
    axes[0, 0].set_ylabel("volumetric IoU (median over objects)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Shape from silhouette: sphere carving and voxel hull", fontsize=10)
    return save_figure(fig, path)
