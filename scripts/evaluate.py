"""Evaluate a trained run: ``python scripts/evaluate.py run_dir=RUN [source=checkpoint|onnx] [paths.renders=DIR]``.

Writes ``RUN/eval/report.json`` (accuracy per bin and sensor, ECE, novelty AUROC),
``accuracy_by_bin.csv``, ``accuracy_by_object.csv``, ``accuracy_vs_extent.csv``,
``confusion.csv`` and PNG figures. Renders the extent-sweep and novelty test sets on first use.
"""

import hydra
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.learn.reporting import summary_lines
from prlearn.tasks.learning import run_evaluate


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    c = plain(cfg)
    report = run_evaluate(c["run_dir"], c["source"], c["progress"], c["routing"], c["paths"]["renders"])
    print("\n".join(summary_lines(report)))


if __name__ == "__main__":
    main()
