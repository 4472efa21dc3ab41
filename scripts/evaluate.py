"""Evaluate a trained run: ``python scripts/evaluate.py run_dir=RUN [source=checkpoint|onnx] [paths.renders=DIR]
['tracks={frames: 30, novel_seed: 7007}'] ['sensor_sweep={name: sensors_b, seed: 4104}'] [out=DIR]``.

Writes ``RUN/eval/report.json`` (accuracy per bin and sensor, ECE, novelty AUROC, and under
``tracks`` the fused tracks), ``accuracy_by_bin.csv``, ``accuracy_by_object.csv``,
``accuracy_vs_extent.csv``, ``confusion.csv``, ``tracks_*.csv``, ``track_fusion.json`` and PNG
figures. Renders the extent-sweep, novelty, sensor-sweep and track test sets on first use
(``overwrite=true``: again, as after their settings or the catalog changed). ``out=DIR`` writes all of it into DIR
instead and leaves ``RUN/eval/`` as it was: an evaluation with other settings beside the run's own.
``members=[RUN2,...] out=DIR`` evaluates the deep ensemble of RUN's bin networks and theirs (``prlearn.learn.ensemble``).
"""

import hydra
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.learn.reporting import summary_lines
from prlearn.tasks.evaluation import run_evaluate


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    c = plain(cfg)
    report = run_evaluate(c["run_dir"], c["source"], c["progress"], c["routing"], c["paths"]["renders"], c["tracks"],
                          c["overwrite"], c["out"], c["sensor_sweep"], c["members"])
    print("\n".join(summary_lines(report)))


if __name__ == "__main__":
    main()
