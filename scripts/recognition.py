"""Keypoint-graph recognition study: ``python scripts/recognition.py [recognition.cnn_run=RUN]``.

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
from prlearn.config import build
from prlearn.files import write_csv, write_json
from prlearn.keypoints.graphs import save_graphs
from prlearn.shape.recognition import RESULT_COLUMNS, RecognitionConfig, run_recognition, summary


@hydra.main(version_base="1.3", config_path="../conf", config_name="recognition")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    c = plain(cfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    config = build(RecognitionConfig, c["recognition"], "recognition")
    rows, graphs = run_recognition(config, c["progress"])
    save_graphs(out / "graphs.npz", graphs)  # the catalog of keypoint graphs, reusable with load_graphs
    table = summary(rows, config)
    write_csv(out / "results.csv", rows, RESULT_COLUMNS)
    write_csv(out / "summary.csv", table, list(table[0]))
    write_json(out / "report.json", {"summary": table})
    for t in table:
        cnn = f", CNN {t['cnn_accuracy']:.2f}" if t["cnn_accuracy"] == t["cnn_accuracy"] else ""
        print(f"{t['case']} {t['level']:g}: recognised {t['recognised']:.2f}, wrong {t['wrong']:.2f}{cnn}")
    print(f"results in {out}")


if __name__ == "__main__":
    main()
