"""Fixtures of the fault-injection suite: one smoke dataset rendered per session, shared read-only."""

from __future__ import annotations

import pytest

from prlearn.config.learning import train_settings
from prlearn.render.dataset import ensure_dataset
from tests.composed import composed


def smoke_config(renders, *overrides: str) -> dict:
    """``experiment=smoke`` trained on bin 0 only, for 3 epochs, from the renders under ``renders``."""
    return composed("train", "experiment=smoke", "bin=0", "trainer.max_epochs=3", f"paths.renders={renders}",
                    "progress=false", *overrides)


@pytest.fixture(scope="session")
def smoke_renders(tmp_path_factory):
    """A renders folder holding the smoke dataset and its outliers (do not write into it)."""
    renders = tmp_path_factory.mktemp("smoke_renders")
    settings = train_settings(smoke_config(renders))
    ensure_dataset(settings.dataset, progress=False)
    ensure_dataset(settings.outliers, progress=False)
    return renders


@pytest.fixture(scope="session")
def trained_bin0(smoke_renders, tmp_path_factory):
    """A smoke run folder whose bin 0 trained 3 epochs, uninterrupted (do not write into it)."""
    from prlearn.tasks.learning import run_train

    return run_train(smoke_config(smoke_renders), tmp_path_factory.mktemp("whole") / "run")
