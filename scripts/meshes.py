"""A catalog's objects as the package reads them: ``python scripts/meshes.py catalog.path=FILE [objects=[...]]``.

Prints and writes (``meshes.csv``, ``report.json`` in the run folder) per object: size, what
renders two-sided, Harris3D and keypoint-graph counts at the object-relative defaults, and
the nearest built-in object by D2 shape distance. Each object's load line (what was read
and repaired) is in the log above the table.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.meshes import run_mesh_report


@hydra.main(version_base="1.3", config_path="../conf", config_name="meshes")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    for r in run_mesh_report(plain(cfg), out)["objects"]:
        keypoints = (f", Harris3D {r['harris3d_keypoints']}, graph {r['graph_points']}" if "graph_points" in r else "")
        print(f"{r['object']} ({r['kind']}): span {r['span_m']:.4g} m, {r['vertices']} vertices"
              f"{', two-sided' if r['two_sided'] else ''}{keypoints}; nearest built-in {r['nearest_builtin']} "
              f"(D2 {r['d2_nearest']:.2f}, same name {r['d2_same_name']:.2f})")
    print(f"results in {out}")


if __name__ == "__main__":
    main()
