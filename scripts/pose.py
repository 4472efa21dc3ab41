"""Monocular pose tracking with sparse 3D key-feature models (seed 001): ``python scripts/pose.py``.

Renders both tests into the Hydra run folder (``approach/`` and ``flyaround/``: 16-bit frames
and ``poses.csv``; reused when present, so ``hydra.run.dir=RUN`` resumes), tracks every
key-feature model and writes ``frames.csv`` (per-frame errors, matches, timings),
``summary.csv`` and ``summary.md`` (the seed's Table 2), one error plot per model and test,
the models as ``model_<name>.csv`` and ``report.json``. Full size:
``python scripts/pose.py camera.render_width=2048``.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.pose import run_pose


@hydra.main(version_base="1.3", config_path="../conf", config_name="pose")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    report = run_pose(plain(cfg), out)
    print(report["table"])
    for s in report["summary"]:
        if s["test"] == "total":
            print(f"{s['model']}: features {s['features_ms']:.0f} ms, matching {s['matching_ms']:.1f} ms, "
                  f"PnP {s['pnp_ms']:.1f} ms, re-acquisition {s['reacquire_ms']:.1f} ms per frame")
    print(f"results in {out}")


if __name__ == "__main__":
    main()
