"""A bad value anywhere in a script's config is a one-line error naming its key, raised before any work starts.

Each case composes the script's config as its ``@hydra.main`` would, with one bad override,
and calls the script's task function: it must raise :class:`PrlearnError` whose single line
starts with the offending key, within seconds (an alarm stops a case that started working).
"""

from __future__ import annotations

import re
import signal

import pytest

from prlearn.errors import PrlearnError
from prlearn.tasks.coi_bias import run_coi_bias
from prlearn.tasks.graph_recognition import run_graph_recognition
from prlearn.tasks.learning import run_train
from prlearn.tasks.pose import run_pose
from prlearn.tasks.render import run_render
from prlearn.tasks.repeatability import run_repeatability_study
from prlearn.tasks.sfs import run_sfs_study
from tests.composed import composed

TASKS = {"render": lambda cfg, out: run_render(cfg), "train": lambda cfg, out: run_train(cfg, out / "run"),
         "coi_bias": run_coi_bias, "pose": run_pose, "sfs": run_sfs_study,
         "repeatability": run_repeatability_study, "graph_recognition": run_graph_recognition}

CASES = [  # (script, override, the key the error must start with)
    ("render", "render.spp=abc", "render.spp"), ("render", "render.spp=-1", "render.spp"),
    ("render", "render.spp=2.5", "render.spp"), ("render", "render.batch_size=0", "render.batch_size"),
    ("render", "render.variant=bogus", "render.variant"),
    # values that cannot work, refused before the dataset's lock is written
    ("render", "camera.focal_length_m=inf", "camera.focal_length_m"), ("render", "camera.width=100000", "camera.width"),
    ("render", "sensor.crisp.read_noise_e=inf", "sensor 'crisp'.read_noise_e"),
    ("render", "sensor.crisp.bias_dn=-5", "sensor 'crisp'.bias_dn"), ("render", "dataset.seed=-1", "dataset.seed"),
    ("render", "render.spp=100000000", "render.spp"),
    ("render", "dataset.images_per_object_per_bin=1000000000", "dataset.images_per_object_per_bin"),
    ("render", "dataset.images_per_object_per_bin=9000000", "dataset.images_per_object_per_bin"),  # the disk
    ("render", "dataset.images_per_object_per_bin=true", "dataset.images_per_object_per_bin"),
    ("render", "dataset.images_per_object_per_bin=abc", "dataset.images_per_object_per_bin"),
    ("render", "dataset.images_per_object_per_bin=0", "dataset.images_per_object_per_bin"),
    ("render", "dataset.splits.train=abc", "dataset.splits"), ("render", "dataset.splits.val=-0.5", "dataset.splits"),
    ("render", "dataset.extent_px=[1]", "dataset.extent_px"), ("render", "dataset.extent_px=abc", "dataset.extent_px"),
    ("render", "dataset.extent_px=[40,10]", "dataset.extent_px"), ("render", "dataset.seed=abc", "dataset.seed"),
    ("render", "dataset.max_offset_px=-1", "dataset.max_offset_px"), ("render", "dataset.name=../up", "dataset.name"),
    ("render", "dataset.name=/abs", "dataset.name"), ("render", "dataset.objects=[nosuch]", "dataset.objects"),
    ("render", "+dataset.bogus=1", "dataset"), ("render", "camera.width=0", "camera.width"),
    ("render", "camera.width=abc", "camera.width"), ("render", "camera.focal_length_m=-1", "camera.focal_length_m"),
    ("render", "camera.pixel_pitch_m=abc", "camera.pixel_pitch_m"),
    ("render", "catalog.path=/nonexistent.yaml", "catalog.path"), ("render", "bins=[]", "bins"),
    ("render", "shard=5 num_shards=2", "shard"), ("render", "shard=abc", "shard"),
    ("render", "num_shards=0", "shard"), ("render", "overwrite=maybe", "overwrite"),
    ("render", "progress=maybe", "progress"),
    ("render", "sensor.crisp.read_noise_e=abc", "sensor.crisp.read_noise_e"),
    ("render", "sensor.crisp.read_noise_e=-5", "sensor 'crisp'.read_noise_e"),
    ("render", "sensor.crisp.exposure=bogus", "sensor 'crisp'.exposure"),
    ("render", "+sensor.crisp.bogus=1", "sensor.crisp"),
    ("train", "data.batch_size=0", "data.batch_size"), ("train", "data.batch_size=abc", "data.batch_size"),
    ("train", "data.source=bogus", "data.source"), ("train", "data.sensors=[nosuch]", "data.sensors"),
    ("train", "data.num_workers=-1", "data.num_workers"), ("train", "data.in_memory=maybe", "data.in_memory"),
    ("train", "data.outliers.seed=abc", "data.outliers.seed"),
    ("train", "trainer.max_epochs=abc", "trainer.max_epochs"), ("train", "trainer.accelerator=bogus", "trainer"),
    ("train", "model.channels=[1,2]", "model.channels"), ("train", "model.input_size=abc", "model.input_size"),
    ("train", "model.dropout=2", "model.dropout"), ("train", "+optim.bogus=1", "optim"),
    ("train", "optim.optimizer.lr=abc", "optim"), ("train", "stream.spp=0", "stream.spp"),
    ("train", "stream.batches_per_epoch=abc", "stream.batches_per_epoch"), ("train", "bin=7", "bin"),
    ("train", "bin=abc", "bin"), ("train", "seed=abc", "seed"), ("train", "routing=bogus", "routing"),
    ("train", "warm_start=maybe", "warm_start"), ("train", "warm_epochs=0", "warm_epochs"),
    ("train", "overwrite=maybe", "overwrite"), ("train", "eval.batch_size=abc", "eval.batch_size"),
    ("train", "eval.extent_sweep.seed=abc", "eval.extent_sweep.seed"),
    ("train", "eval.sensor_sweep.nominal=nosuch", "eval.sensor_sweep.nominal"),
    ("train", "callbacks.model_checkpoint.mode=bogus", "callbacks.model_checkpoint"),
    ("train", "logger.csv._target_=nosuch.Logger", "logger.csv"),
    ("coi_bias", "study.sensors=[nosuch]", "study.sensors"), ("coi_bias", "study.threshold_sigma=abc", "study.threshold_sigma"),
    ("coi_bias", "study.threshold_sigma=-1", "study.threshold_sigma"), ("coi_bias", "catalog_study=maybe", "catalog_study"),
    ("coi_bias", "study.extent_bands_px=[8]", "study.extent_bands_px"),
    ("coi_bias", "analytic.render_check.spp=0", "analytic.render_check.spp"),  # was SIGFPE in the renderer
    ("coi_bias", "analytic.render_check.size_px=0", "analytic.render_check.size_px"),
    ("coi_bias", "analytic.primitives.phase_step_deg=0", "analytic.primitives.phase_step_deg"),
    ("coi_bias", "analytic.render_check.spp=abc", "analytic.render_check.spp"),
    ("coi_bias", "analytic.primitives.resolution=abc", "analytic.primitives.resolution"),
    ("pose", "target.max_edge_m=abc", "target.max_edge_m"), ("pose", "target.max_edge_m=-1", "target.max_edge_m"),
    ("pose", "target.object=nosuch", "target.object"), ("pose", "catalog.path=/nonexistent.yaml", "catalog.path"),
    ("pose", "harris.radius_fraction=0", "harris.radius_fraction"), ("pose", "tests=[nosuch]", "tests"),
    ("pose", "models=[nosuch]", "models"), ("pose", "harris.radius_m=abc", "harris.radius_m"),
    ("pose", "harris.radius_m=0", "harris.radius_m"), ("pose", "tracker.gate_px=abc", "tracker.gate_px"),
    ("pose", "tracker.velocity_smoothing=1.5", "tracker.velocity_smoothing"),
    ("pose", "tracker.roi_margin=-1", "tracker.roi_margin"),
    ("pose", "scenario.frame_rate_hz=0", "scenario.frame_rate_hz"), ("pose", "render.spp=abc", "render.spp"),
    ("pose", "render.variant=bogus", "render.variant"),
    ("sfs", "sfs.objects=[nosuch]", "sfs.objects"), ("sfs", "catalog.path=/nonexistent.yaml", "catalog.path"),
    ("sfs", "sfs.methods=[bogus]", "sfs.methods"),
    ("sfs", "sfs.views=[0]", "sfs.views"), ("sfs", "sfs.views=abc", "sfs.views"), ("sfs", "sfs.spp=abc", "sfs.spp"),
    ("repeatability", "study.meshes=[nosuch]", "study.meshes"),
    ("repeatability", "catalog.path=/nonexistent.yaml", "catalog.path"),
    ("repeatability", "study.operators=[bogus]", "study.operators"),
    ("repeatability", "study.levels=abc", "study.levels"), ("repeatability", "study.trials=0", "study.trials"),
    ("repeatability", "picture.mesh=nosuch", "picture.mesh"), ("repeatability", "picture.operator=bogus", "picture.operator"),
    ("graph_recognition", "graph_recognition.objects=[nosuch]", "graph_recognition.objects"),
    ("graph_recognition", "catalog.path=/nonexistent.yaml", "catalog.path"),
    ("graph_recognition", "graph_recognition.trials=abc", "graph_recognition.trials"),
    ("graph_recognition", "graph_recognition.cnn_run=/nonexistent", "graph_recognition.cnn_run"),
    ("graph_recognition", "graph_recognition.sfs_methods=[bogus]", "graph_recognition.sfs_methods"),
]


class StartedWorking(Exception):
    """The case passed validation and began rendering or computing."""


@pytest.fixture
def alarm():
    def ring(*_):
        raise StartedWorking

    previous = signal.signal(signal.SIGALRM, ring)
    signal.alarm(30)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


@pytest.mark.parametrize("script, override, key", CASES, ids=[f"{s}:{o}" for s, o, _ in CASES])
def test_a_bad_value_is_a_one_line_error_naming_its_key_before_any_work(tmp_path, alarm, script, override, key):
    cfg = composed(script, f"paths.renders={tmp_path}/renders", f"paths.outputs={tmp_path}/outputs", "progress=false",
                   *override.split())
    with pytest.raises(PrlearnError) as error:
        TASKS[script](cfg, tmp_path / "out")
    message = str(error.value)
    assert "\n" not in message and re.match(re.escape(key), message), message
    assert not (tmp_path / "renders").exists() or not any((tmp_path / "renders").rglob("*.png"))
    assert not list(tmp_path.rglob("config.yaml")), "a refused start left a dataset lock or run config behind"


def test_the_suite_covers_every_script():
    assert {s for s, _, _ in CASES} == set(TASKS)
