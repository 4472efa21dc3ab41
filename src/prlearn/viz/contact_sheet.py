"""Contact sheet of a rendered dataset: one image per object (rows) and phase bin (columns)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from prlearn.files import read_csv, read_png  # noqa: E402
from prlearn.viz.figure import save_figure  # noqa: E402


def _pick(rows: list[dict]) -> dict[tuple[str, int], dict]:
    """Per (object, bin), the largest lit test image (else any split's)."""
    def score(r: dict) -> tuple:
        return float(r["radiance_peak"]) > 0, r["split"] == "test", float(r["extent_px"])

    best: dict[tuple[str, int], dict] = {}
    for r in rows:
        key = (r["object"], int(r["bin"]))
        if key not in best or score(r) > score(best[key]):
            best[key] = r
    return best


def contact_sheet(dataset: Path, folder: str = "crisp", out: Path | None = None) -> Path:
    """Write ``contact_sheet.png`` (objects x bins, images from ``folder``, gamma 0.5 for visibility); returns its path."""
    dataset = Path(dataset)
    rows = read_csv(dataset / "manifest.csv")
    if not (dataset / folder).is_dir():
        folder = "clean"
    picks = _pick(rows)
    objects = list(dict.fromkeys(r["object"] for r in rows))
    bins = sorted({int(r["bin"]) for r in rows})
    fig, axes = plt.subplots(len(objects), len(bins), figsize=(1.3 * len(bins) + 1, 1.3 * len(objects)),
                             squeeze=False)
    for i, name in enumerate(objects):
        for j, b in enumerate(bins):
            ax = axes[i, j]
            ax.set_xticks([]), ax.set_yticks([])
            row = picks.get((name, b))
            if row is not None:
                img = read_png(dataset / folder / row["file"]).astype(float)
                img = np.clip((img - np.percentile(img, 1)) / max(img.max() - np.percentile(img, 1), 1), 0, 1)
                ax.imshow(img**0.5, cmap="gray", vmin=0, vmax=1)
                ax.set_title(f"{float(row['phase_deg']):.0f}° {float(row['extent_px']):.0f}px", fontsize=6)
            if j == 0:
                ax.set_ylabel(name, fontsize=8)
            if i == len(objects) - 1:
                ax.set_xlabel(f"bin {b}", fontsize=8)
    fig.suptitle(f"{dataset.name} ({folder})", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, Path(out) if out else dataset / "contact_sheet.png", dpi=80)
