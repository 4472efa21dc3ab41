"""Keypoint-graph recognition study: ``python scripts/graph_recognition.py [graph_recognition.cnn_run=RUN]``.

Writes into the run folder: ``results.csv`` (object, kind, case, level, trial, predicted,
recognised, wrong, score, precision), ``graphs.npz`` (the catalog of keypoint graphs, for
``load_graphs``), ``summary.csv`` (rates per case and level, with the CNN's accuracy at the
silhouette extents when ``cnn_run`` is given) and ``report.json``.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.graph_recognition import run_graph_recognition


@hydra.main(version_base="1.3", config_path="../conf", config_name="graph_recognition")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    for t in run_graph_recognition(plain(cfg), out)["summary"]:
        cnn = f", CNN {t['cnn_accuracy']:.2f}" if t["cnn_accuracy"] == t["cnn_accuracy"] else ""
        print(f"{t['case']} {t['level']:g}: recognised {t['recognised']:.2f}, wrong {t['wrong']:.2f}{cnn}")
    print(f"results in {out}")


if __name__ == "__main__":
    main()
