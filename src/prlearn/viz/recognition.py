"""Figures of a recogniser evaluation: confusion matrix, accuracy versus extent, novelty scores, tracks."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import MaxNLocator

from prlearn.viz.figure import save_figure


def plot_confusion(confusion: np.ndarray, names: tuple[str, ...], path: Path) -> Path:
    """Row-normalised confusion matrix (true object down, predicted across)."""
    rates = confusion / np.maximum(confusion.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(7, 6))
    im = ax.imshow(rates, cmap="viridis", vmin=0, vmax=1)
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right")
    ax.set_yticks(range(len(names)), names)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    for i in range(len(names)):
        for j in range(len(names)):
            if rates[i, j] >= 0.01:
                ax.text(j, i, f"{100 * rates[i, j]:.0f}", ha="center", va="center", fontsize=7,
                        color="black" if rates[i, j] > 0.5 else "white")
    fig.colorbar(im, ax=ax, label="fraction of true object")
    ax.set_title("Test confusion (all bins, all sensors), %")
    return save_figure(fig, path)


def _accuracy_curves(curves: dict[str, tuple[list[float], list[float]]], path: Path, num_classes: int, xlabel: str,
                     title: str) -> Path:
    """Test accuracy (%) against x, one labelled line per entry of ``curves`` (label: (x, accuracy in [0, 1])),
    with the chance level."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, (x, accuracy) in curves.items():
        ax.plot(x, [100 * a for a in accuracy], marker="o", ms=3, label=label)
    ax.axhline(100 / num_classes, color="grey", ls=":", lw=1, label=f"chance ({num_classes} objects)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("test accuracy (%)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title)
    return save_figure(fig, path)


def plot_accuracy_vs_extent(rows: list[dict], path: Path, num_classes: int) -> Path:
    """Accuracy against apparent extent (bounding-sphere diameter, px), one line per sensor setting."""
    curves = {}
    for sensor in dict.fromkeys(r["sensor"] for r in rows):
        sel = [r for r in rows if r["sensor"] == sensor]
        curves[sensor] = ([(r["extent_lo_px"] + r["extent_hi_px"]) / 2 for r in sel], [r["accuracy"] for r in sel])
    return _accuracy_curves(curves, path, num_classes, "apparent extent (px)", "Recognition versus apparent size")


def plot_accuracy_by_lit_radius(rows: list[dict], path: Path, num_classes: int) -> Path:
    """Accuracy against the lit blob's radius of gyration (px; ``accuracy_by_lit_radius`` rows), one line per bin.

    Each range is drawn at its centre; the open last range at 1.25 x its lower edge.
    """
    curves = {}
    for k in dict.fromkeys(r["bin"] for r in rows):
        sel = [r for r in rows if r["bin"] == k]
        x = [(r["radius_lo_px"] + r["radius_hi_px"]) / 2 if np.isfinite(r["radius_hi_px"]) else 1.25 * r["radius_lo_px"]
             for r in sel]
        curves[f"bin {k}"] = (x, [r["accuracy"] for r in sel])
    return _accuracy_curves(curves, path, num_classes, "radius of gyration of the lit blob (px)",
                            "Recognition versus the lit, resolved part")


def plot_novelty(known: np.ndarray, novel: np.ndarray, path: Path, score: str = "energy") -> Path:
    """Histograms of a novelty score for known and held-out objects."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    bins = np.linspace(min(known.min(), novel.min()), max(known.max(), novel.max()), 50)
    ax.hist(known, bins=bins, alpha=0.6, density=True, label="known objects (test)")
    ax.hist(novel, bins=bins, alpha=0.6, density=True, label="held-out objects")
    ax.set_xlabel(f"{score} score (higher: more novel)")
    ax.set_ylabel("density")
    ax.legend()
    ax.set_title("Novelty detection")
    return save_figure(fig, path)


def plot_sensor_sweep(rows: list[dict], path: Path) -> Path:
    """Accuracy (all bins, and per bin) against each swept sensor parameter, the nominal value marked."""
    parameters = [p for p in ("psf_sigma_px", "read_noise_e", "peak_fraction") if any(r["parameter"] == p for r in rows)]
    labels = {"psf_sigma_px": "PSF sigma (px)", "read_noise_e": "read noise (e-)", "peak_fraction": "peak / full well"}
    fig, axes = plt.subplots(1, len(parameters), figsize=(4 * len(parameters), 3.4), squeeze=False, sharey=True)
    nominal = [r for r in rows if r["parameter"] == "nominal"]
    for ax, p in zip(axes[0], parameters):
        for k in sorted({r["bin"] for r in rows}, key=str):
            line = sorted((r[p], r["accuracy"]) for r in rows if r["bin"] == k and r["parameter"] in (p, "nominal"))
            if line:
                x, y = zip(*line)
                ax.plot(x, y, "o-" if k == "all" else ".-", lw=2.5 if k == "all" else 1,
                        color="black" if k == "all" else None, label="all bins" if k == "all" else f"bin {k}")
        if nominal:
            ax.axvline(nominal[0][p], color="grey", ls=":", lw=1)
        ax.set_xlabel(labels[p])
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("test accuracy")
    axes[0][0].set_ylim(0, 1)
    axes[0][-1].legend(fontsize=7, loc="lower left")
    fig.suptitle("Accuracy versus the sensor (each parameter varied alone around the nominal sensor)", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_track_accuracy(by_frames: dict[str, list[float]], path: Path, title: str = "Recognition over a track") -> Path:
    """Accuracy of the fused track posterior against the number of frames fused, per bin and overall."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for key, values in by_frames.items():
        frames = np.arange(1, len(values) + 1)
        overall = key == "all"
        ax.plot(frames, 100 * np.asarray(values), "o-" if overall else ".-", ms=3, lw=2.5 if overall else 1,
                color="black" if overall else None, label="all bins" if overall else f"bin {key}")
    ax.axhline(99, color="grey", ls=":", lw=1, label="99 %")
    ax.set_xlabel("frames fused")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("test tracks correct (%)")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title)
    return save_figure(fig, path)


def plot_track_posteriors(known: np.ndarray, labels: np.ndarray, bins: np.ndarray, novel: np.ndarray, path: Path,
                          per_bin: int = 2) -> Path:
    """Fused posterior against frames: the true class of ``per_bin`` known test tracks per bin (solid) and the
    most probable known class of as many held-out tracks (dashed); posteriors [K, T, C]."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    frames = np.arange(1, known.shape[1] + 1)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k in np.unique(bins):
        for j, row in enumerate(np.flatnonzero(bins == k)[:per_bin]):
            ax.plot(frames, known[row, :, labels[row]], color=colours[int(k) % len(colours)], lw=1,
                    label=f"bin {k}: true class" if j == 0 else None)
    for row in range(min(len(novel), per_bin * len(np.unique(bins)))):
        ax.plot(frames, novel[row].max(axis=-1), color="grey", ls="--", lw=1,
                label="held-out object: top class" if row == 0 else None)
    ax.set_xlabel("frames fused")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("fused posterior")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("Posterior trajectories of a few tracks")
    return save_figure(fig, path)
