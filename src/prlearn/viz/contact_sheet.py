"""Contact sheet of a rendered dataset: one image per object (rows) and phase bin (columns)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from prlearn.render.store import Manifest, StoredDataset  # noqa: E402
from prlearn.viz.figure import save_figure  # noqa: E402


def _pick(manifest: Manifest) -> dict[tuple[str, int], int]:
    """Per (object, bin), the row of the largest lit test image (else any split's)."""
    lit, test, extent = manifest["radiance_peak"] > 0, manifest["split"] == "test", manifest["extent_px"]
    best: dict[tuple[str, int], int] = {}
    for i in range(len(manifest)):
        key = (str(manifest["object"][i]), int(manifest["bin"][i]))
        j = best.get(key)
        if j is None or (lit[i], test[i], extent[i]) > (lit[j], test[j], extent[j]):
            best[key] = i
    return best


def contact_sheet(dataset: Path, folder: str = "crisp", out: Path | None = None) -> Path:
    """Write ``contact_sheet.png`` (objects x bins, images from ``folder``, gamma 0.5 for visibility); returns its path."""
    store = StoredDataset.open(dataset)
    manifest = store.manifest
    if not (store.path / folder).is_dir():
        folder = "clean"
    picks = _pick(manifest)
    objects = list(dict.fromkeys(str(o) for o in manifest["object"]))
    bins = sorted({int(b) for b in manifest["bin"]})
    fig, axes = plt.subplots(len(objects), len(bins), figsize=(1.3 * len(bins) + 1, 1.3 * len(objects)),
                             squeeze=False)
    for i, name in enumerate(objects):
        for j, b in enumerate(bins):
            ax = axes[i, j]
            ax.set_xticks([]), ax.set_yticks([])
            row = picks.get((name, b))
            if row is not None:
                img = store.read(folder, manifest["file"][row]).astype(float)
                img = np.clip((img - np.percentile(img, 1)) / max(img.max() - np.percentile(img, 1), 1), 0, 1)
                ax.imshow(img**0.5, cmap="gray", vmin=0, vmax=1)
                ax.set_title(f"{manifest['phase_deg'][row]:.0f}° {manifest['extent_px'][row]:.0f}px", fontsize=6)
            if j == 0:
                ax.set_ylabel(name, fontsize=8)
            if i == len(objects) - 1:
                ax.set_xlabel(f"bin {b}", fontsize=8)
    fig.suptitle(f"{store.path.name} ({folder})", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, Path(out) if out else store.path / "contact_sheet.png", dpi=80)
