"""Centre-of-intensity bias study: ``python scripts/coi_bias.py [dataset.name=NAME] [catalog_study=false]``.

Writes into the Hydra run folder: ``sphere_offsets.csv/.png`` (closed forms), ``render_check.csv``
(Mitsuba spheres against them), ``perspective_error.png``, ``tables/*.npz`` and
``primitive_offsets.csv/.png`` (ellipsoid, box, cylinder over attitude), and for the catalog
``summary.csv``, ``error_by_bin.png``, ``error_by_extent.png``; ``report.json`` holds the headline
figures. The dataset is rendered first when it is missing.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.coi_bias import run_coi_bias


@hydra.main(version_base="1.3", config_path="../conf", config_name="coi_bias")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    report = run_coi_bias(plain(cfg), out)
    for kind, methods in report.get("catalog", {}).get("by_kind", {}).items():
        print(kind + ": " + ", ".join(f"{m} {v['mean_px']:.2f} px ({v['mean_urad']:.0f} urad)"
                                      for m, v in methods.items()))
    print(f"rendered sphere check: max |error| {report['analytic']['render_check_max_relative_error_pct']:.2f} %")
    print(f"results in {out}")


if __name__ == "__main__":
    main()
