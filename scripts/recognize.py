"""Which object is in each frame, or is it unknown: ``python scripts/recognize.py run=RUN images=DIR phases=FILE``.

``run``: a training run folder or its exported ``recognizer.onnx``; ``images``: a folder (or glob) of 16-bit PNG,
FITS or ``.npy`` frames; the phase angle of each from a CSV (``phases=FILE``: ``file,phase_deg[,track]``) or a FITS
header keyword (``phase_key=PHASE``). Writes ``recognitions.csv`` (``prlearn.tasks.recognize``) into the Hydra run
folder and prints a summary.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.recognize import run_recognize, summary_lines


@hydra.main(version_base="1.3", config_path="../conf", config_name="recognize")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    report = run_recognize(plain(cfg), Path(HydraConfig.get().runtime.output_dir))
    print("\n".join(summary_lines(report)))


if __name__ == "__main__":
    main()
