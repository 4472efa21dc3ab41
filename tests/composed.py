"""Compose the shipped configs as the scripts do, outside a running Hydra app (no run folder)."""

from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

# Importing these registers the config-group and task defaults in Hydra's ConfigStore, as the scripts' imports do.
import prlearn.config.learning  # noqa: F401 (and prlearn.config, its parent)
import prlearn.tasks.coi_bias  # noqa: F401
import prlearn.tasks.graph_recognition  # noqa: F401
import prlearn.tasks.pose  # noqa: F401
import prlearn.tasks.repeatability  # noqa: F401
import prlearn.tasks.sfs  # noqa: F401

CONF = Path(__file__).resolve().parents[1] / "conf"
PRIMARY = sorted(p.stem for p in CONF.glob("*.yaml"))


def composed(config_name: str = "train", *overrides: str) -> dict:
    """The composed config as a plain, resolved dict (``hydra`` dropped: its run folder needs a running app)."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=["paths.renders=/renders", "paths.outputs=/outputs",
                                                          *overrides])
    plain = OmegaConf.to_container(cfg, resolve=False)
    plain.pop("hydra", None)
    return OmegaConf.to_container(OmegaConf.create(plain), resolve=True)
