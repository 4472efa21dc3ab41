"""Shared fixtures: tiny cameras and dataset specs, so the default suite stays fast."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from prlearn.catalog import CatalogObject
from prlearn.geometry.camera import PinholeCamera
from prlearn.render.spec import DatasetSpec
from prlearn.render.variant import is_vectorized, resolve_variant


@pytest.fixture(scope="session")
def variant() -> str:
    """The variant the suite runs on: llvm where libLLVM works, else scalar (set PRLEARN_TEST_VARIANT to force)."""
    import os

    return resolve_variant(os.environ.get("PRLEARN_TEST_VARIANT", "auto"))


@pytest.fixture(scope="session")
def fast_spp(variant) -> int:
    return 16 if is_vectorized(variant) else 4


def sphere_object(material: str = "lambert", radius: float = 1.0, subdivisions: int = 5) -> CatalogObject:
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return CatalogObject("sphere", "asteroid", 0, mesh, np.zeros(len(mesh.faces), dtype=np.int32), (material,))


@pytest.fixture
def tiny_spec(tmp_path, variant):
    """A 2-object, 2-bin dataset of 24 x 24 images: seconds on any variant."""
    def make(**overrides) -> DatasetSpec:
        values = dict(
            name="tiny", root=tmp_path / "renders", objects=("voyager", "bennu"), images_per_object_per_bin=4,
            split_fractions=(0.5, 0.25, 0.25), bins=DatasetSpec().bins[:2], extent_px=(8.0, 16.0),
            camera=PinholeCamera(width=24, height=24), spp=4, variant=variant, batch_size=5,
        )
        values.update(overrides)
        return DatasetSpec(**values)
    return make


@pytest.fixture
def dataset(tiny_spec):
    """The path of a rendered tiny dataset (the ``tiny_spec`` defaults: 2 objects, 2 bins, 24 x 24 images)."""
    from prlearn.render import render_dataset

    spec = tiny_spec()
    render_dataset(spec, progress=False)
    return spec.path


ROOT = Path(__file__).resolve().parents[1]


def run_script(name, cwd, *overrides):
    """``python scripts/<name>.py overrides...`` in ``cwd``, as a user runs it (the suite's variant for renders)."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    variant = os.environ.get("PRLEARN_TEST_VARIANT")
    extra = [f"render.variant={variant}"] if variant and name in ("pipeline", "train") else []
    return subprocess.run([sys.executable, str(ROOT / "scripts" / f"{name}.py"), *overrides, *extra],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=600)


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory):
    """``scripts/pipeline.py experiment=smoke`` once per session: (its folder, the run folder, its stdout). Tests that
    write into the run take a copy or leave its files as an evaluation of the same run would."""
    tmp = tmp_path_factory.mktemp("smoke")
    run = tmp / "run"
    result = run_script("pipeline", tmp, "experiment=smoke", f"paths.renders={tmp}/renders",
                        f"paths.outputs={tmp}/outputs", "progress=false", f"hydra.run.dir={run}")
    assert result.returncode == 0, result.stderr[-3000:]
    return tmp, run, result.stdout
