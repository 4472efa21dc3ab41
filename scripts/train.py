"""Train the per-bin recognisers: ``python scripts/train.py [experiment=quick] [bin=all|k] [optim=sgd_paper]``.

Renders the run's dataset first when it is missing, then trains every bin (or ``bin=k``;
``-m bin=0,1,2,3,4`` runs them as a Hydra multirun into one run folder). Everything of
the run goes to its Hydra folder RUN (printed at the end): ``config.yaml``, per-bin
checkpoints and logs. Re-running with ``hydra.run.dir=RUN`` resumes from the last checkpoints.
"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.learn.ranks import is_rank_zero
from prlearn.tasks.learning import run_train


@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    run_dir = run_train(plain(cfg), HydraConfig.get().runtime.output_dir)
    if is_rank_zero():
        print(f"run folder: {run_dir}")


if __name__ == "__main__":
    main()
