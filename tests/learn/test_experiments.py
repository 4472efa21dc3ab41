"""Every experiment config composes into a valid run: the ones CI cannot train (paper) fail here on a typo."""

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from prlearn.config import dataset_spec
from prlearn.learn.module import RecognizerModule
from prlearn.learn.training import _trainer, bins_to_train, model_config, outlier_spec, recipe_dict

CONF = Path(__file__).resolve().parents[2] / "conf"
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


def _config(*overrides: str) -> dict:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="train", overrides=["paths.renders=/renders", "paths.outputs=/outputs", *overrides])
    plain = OmegaConf.to_container(cfg, resolve=False)
    plain.pop("hydra", None)  # run folders need a running Hydra app
    return OmegaConf.to_container(OmegaConf.create(plain), resolve=True)


def test_the_three_experiments_are_there():
    assert {"quick", "smoke", "paper"} <= set(EXPERIMENTS)


@pytest.mark.parametrize("experiment", EXPERIMENTS)
@pytest.mark.parametrize("optim", ["default", "sgd_paper"])
def test_experiment_builds_dataset_network_recipe_and_trainer(experiment, optim, tmp_path):
    cfg = _config(f"experiment={experiment}", f"optim={optim}")
    spec = dataset_spec(cfg)
    assert spec.name == cfg["dataset"]["name"] and spec.images_per_object_per_bin >= 1
    outliers = outlier_spec(cfg)
    assert (outliers is None) == (optim == "sgd_paper")  # outlier exposure is part of the default recipe only
    assert bins_to_train(cfg) == list(range(len(spec.bins)))
    names = [str(i) for i in range(model_config(cfg).num_classes)]
    module = RecognizerModule(model_config(cfg).as_dict(), recipe_dict(cfg), names, 0).eval()
    with torch.no_grad():
        logits = module(torch.rand(2, 1, spec.camera.height, spec.camera.width) * 0.01)
    assert logits.shape == (2, len(names))
    for k in range(len(spec.bins)):  # Lightning itself checks the trainer keys (a typo is a one-line error)
        assert _trainer(cfg, tmp_path / f"bin{k}", False, k).max_epochs >= 1


def test_python_defaults_are_the_shipped_config():
    """FiveConvNet() and Recipe() from Python build what `scripts/train.py` trains (outlier exposure needs its data)."""
    import dataclasses

    import yaml

    from prlearn.learn.model import ModelConfig
    from prlearn.learn.module import Recipe

    model = yaml.safe_load((CONF / "model" / "five_conv.yaml").read_text())
    assert ModelConfig() == ModelConfig.from_dict(model)
    recipe = yaml.safe_load((CONF / "optim" / "default.yaml").read_text())
    assert dataclasses.replace(Recipe(), outlier_weight=recipe["outlier_weight"]) == Recipe.from_dict(recipe)
