"""The COI study runs on experiment=quick_stored's dataset: one rendering serves both (a mismatch would be a lock
error)."""

from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from prlearn.config import dataset_spec

CONF = Path(__file__).resolve().parents[2] / "conf"


def _spec(config_name: str, *overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=["paths.renders=/renders", "paths.outputs=/outputs", *overrides])
    plain = OmegaConf.to_container(cfg, resolve=False)
    plain.pop("hydra", None)  # run folders need a running Hydra app; the dataset does not
    return dataset_spec(OmegaConf.to_container(OmegaConf.create(plain), resolve=True))


def test_coi_study_and_the_stored_quick_experiment_name_the_same_dataset():
    stored, coi = _spec("train", "experiment=quick_stored"), _spec("coi_bias")
    assert stored.name == coi.name == "quick"
    assert stored == coi
