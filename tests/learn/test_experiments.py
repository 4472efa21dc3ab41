"""Every shipped experiment and config group composes and instantiates: the ones CI cannot train (paper, ddp)
fail here on a typo."""

from pathlib import Path
from types import SimpleNamespace

import lightning as L
import pytest
import torch
from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint

from prlearn.config.learning import eval_settings, train_settings
from prlearn.errors import PrlearnError
from prlearn.learn.logs import MetricsCSVLogger
from prlearn.learn.module import Recipe, RecognizerModule
from prlearn.learn.training import build_trainer
from tests.composed import CONF, PRIMARY, composed

EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))
TRAINERS = sorted(p.stem for p in (CONF / "trainer").glob("*.yaml"))


def test_the_three_experiments_and_trainers_are_there():
    assert {"quick", "smoke", "paper"} <= set(EXPERIMENTS) and {"cpu", "gpu", "ddp"} <= set(TRAINERS)


@pytest.mark.parametrize("name", PRIMARY)
def test_every_primary_config_composes(name):
    overrides = ["run_dir=/runs/x"] if name == "evaluate" else []
    cfg = composed(name, *overrides)
    assert cfg and "paths" in cfg


@pytest.mark.parametrize("experiment", EXPERIMENTS)
@pytest.mark.parametrize("optim", ["default", "sgd_paper"])
def test_experiment_builds_dataset_network_recipe_trainer_and_evaluation(experiment, optim, tmp_path):
    cfg = composed("train", f"experiment={experiment}", f"optim={optim}")
    settings = train_settings(cfg)
    assert settings.dataset.name == cfg["dataset"]["name"] and settings.dataset.images_per_object_per_bin >= 1
    assert (settings.outliers is None) == (optim == "sgd_paper")  # outlier exposure is the default recipe's only
    assert settings.bins == tuple(range(len(settings.dataset.bins)))
    names = [str(i) for i in range(settings.model.num_classes)]
    module = RecognizerModule(settings.model.as_dict(), settings.recipe.as_dict(), names, 0).eval()
    with torch.no_grad():
        logits = module(torch.rand(2, 1, settings.dataset.camera.height, settings.dataset.camera.width) * 0.01)
    assert logits.shape == (2, len(names))
    assert isinstance(module.make_optimizer(), torch.optim.SGD if optim == "sgd_paper" else torch.optim.AdamW)
    for k in settings.bins:
        trainer = build_trainer(settings, tmp_path / f"bin{k}", k)
        assert trainer.max_epochs == settings.epochs(k) >= 1
        checkpoint = next(c for c in trainer.callbacks if isinstance(c, ModelCheckpoint))
        assert checkpoint.dirpath == str(tmp_path / f"bin{k}" / "checkpoints") and checkpoint.filename == "best"
    evaluation = eval_settings(cfg)
    assert evaluation.test == settings.dataset and evaluation.novel.catalog_path == "novel"


def _stream_batch(settings) -> int:
    st = settings.stream
    return settings.model.num_classes * st.views_per_object * st.sensor_draws + st.outliers_per_batch


def test_large_batches_train_at_the_scaled_rate_and_the_60_image_stream_batches_at_the_recipes():
    """quick_stored steps on 256 stored crops and quick on 240-image pool batches, both at sqrt(4) x the recipe's
    rate; the fresh-stream experiments step on 60-image batches, measured at the recipe's own rate
    (docs/recognition.md, Recipes and the pool of views)."""
    recipe_lr = Recipe().optimizer["lr"]
    stored = train_settings(composed("train", "experiment=quick_stored"))
    assert stored.data.source == "stored" and stored.data.batch_size == 256
    assert stored.recipe.optimizer["lr"] == pytest.approx(2 * recipe_lr)
    quick = train_settings(composed("train", "experiment=quick"))
    assert quick.data.source == "stream" and quick.stream.pool_batches > 0 and _stream_batch(quick) == 240
    assert quick.recipe.optimizer["lr"] == pytest.approx(2 * recipe_lr)
    streamed = {e: train_settings(composed("train", f"experiment={e}")) for e in EXPERIMENTS if e != "quick"}
    streamed = {e: s for e, s in streamed.items() if s.data.source == "stream"}
    assert {"quick_stream", "quick_pool", "paper"} <= set(streamed)
    assert all(_stream_batch(s) == 60 and s.recipe.optimizer["lr"] == recipe_lr for s in streamed.values())


def test_the_main_job_trains_on_twice_the_stored_training_views_through_the_test_sets_sensors():
    """experiment=quick: a pool of 2 x quick_stored's training views per bin at its samples per pixel, seen through
    the stored crisp and blurry sensors, in quick_stored's steps per epoch and epochs, its networks flooring the sky's
    noise; its stored validation and test views are quick_stored's, by seed."""
    quick = train_settings(composed("train", "experiment=quick"))
    stored = train_settings(composed("train", "experiment=quick_stored"))
    st, objects = quick.stream, quick.model.num_classes
    train_views = round(stored.dataset.images_per_object_per_bin * stored.dataset.split_fractions[0])
    assert st.pool_batches * st.views_per_object == 2 * train_views
    assert st.sensor_source == "stored" and st.sensor_draws == len(quick.dataset.sensors) == 2
    assert quick.model.noise_floor == 3.0 and stored.model.noise_floor == 0.0  # quick_stored: the former input
    assert st.spp == stored.dataset.spp and quick.dataset.sensors == stored.dataset.sensors
    stored_epoch = objects * train_views * 2 * (1 + 1 / 14)  # both sensors and the outliers (1,920 a bin)
    assert st.batches_per_epoch * _stream_batch(quick) == pytest.approx(stored_epoch, rel=0.01)
    assert [quick.epochs(k) for k in quick.bins] == [stored.epochs(k) for k in stored.bins]
    assert quick.dataset.images_per_object_per_bin * quick.dataset.split_fractions[1] == \
        stored.dataset.images_per_object_per_bin * stored.dataset.split_fractions[1]


@pytest.mark.parametrize("trainer, expected", [
    ("cpu", {"accelerator": "cpu", "devices": 1, "strategy": "auto"}),
    ("gpu", {"accelerator": "gpu", "devices": 1, "strategy": "auto"}),
    ("ddp", {"accelerator": "gpu", "devices": 2, "strategy": "ddp"}),
])
def test_every_trainer_option_composes_into_lightning_arguments(trainer, expected, tmp_path):
    node = composed("train", f"trainer={trainer}")["trainer"]
    assert node["_target_"] == "lightning.Trainer" and node["max_epochs"] >= 1
    assert {k: node[k] for k in expected} == expected
    if trainer == "cpu":  # the others need GPUs to instantiate
        assert isinstance(build_trainer(train_settings(composed("train")), tmp_path, 0), L.Trainer)


def test_adding_early_stopping_is_a_config_choice(tmp_path):
    settings = train_settings(composed("train", "callbacks=early_stopping", "callbacks.early_stopping.patience=2"))
    trainer = build_trainer(settings, tmp_path, 0)
    stop = next(c for c in trainer.callbacks if isinstance(c, EarlyStopping))
    assert stop.patience == 2 and stop.monitor == "val_acc"
    assert [type(x) for x in trainer.loggers] == [MetricsCSVLogger] and trainer.loggers[0].save_dir == str(tmp_path)


def test_a_bad_target_is_a_one_line_error_naming_the_entry(tmp_path):
    settings = train_settings(composed("train", "+callbacks.broken._target_=lightning.NoSuchCallback"))
    with pytest.raises(PrlearnError, match="^callbacks.broken: ") as info:
        build_trainer(settings, tmp_path, 0)
    assert "\n" not in str(info.value)


def test_a_bad_trainer_argument_is_a_one_line_error(tmp_path):
    settings = train_settings(composed("train", "+trainer.no_such_flag=1"))
    with pytest.raises(PrlearnError, match="^trainer: .*no_such_flag") as info:
        build_trainer(settings, tmp_path, 0)
    assert "\n" not in str(info.value)


def test_the_checkpoint_callback_cannot_be_left_out():
    with pytest.raises(PrlearnError, match="callbacks: need a 'model_checkpoint' entry"):
        train_settings(composed("train", "~callbacks.model_checkpoint"))


def test_another_scheduler_is_a_config_choice():
    cfg = composed("train", "optim.scheduler._target_=torch.optim.lr_scheduler.CosineAnnealingLR",
                   "~optim.scheduler.pct_start")
    module = RecognizerModule(train_settings(cfg).model.as_dict(), train_settings(cfg).recipe.as_dict(),
                              [str(i) for i in range(14)], 0)
    module._trainer = SimpleNamespace(estimated_stepping_batches=7)  # what configure_optimizers reads of a Trainer
    scheduler = module.configure_optimizers()["lr_scheduler"]["scheduler"]
    assert isinstance(scheduler, torch.optim.lr_scheduler.CosineAnnealingLR) and scheduler.T_max == 7


def test_evaluation_reads_the_datasets_from_another_renders_folder_when_told():
    cfg = composed("train", "experiment=smoke")
    moved = eval_settings(cfg, "/elsewhere")
    assert {spec.root for spec in (moved.test, moved.extent, moved.novel)} == {Path("/elsewhere")}
    assert eval_settings(cfg).test.root == Path("/renders") and moved.test.lock() == eval_settings(cfg).test.lock()


@pytest.mark.parametrize("task, key, schema, override, field, value", [
    ("pose", "tracker", "prlearn.pose.tracker.TrackerConfig", "tracker.gate_px=5", "gate_px", 5.0),
    ("sfs", "sfs", "prlearn.shape.study.SfsConfig", "sfs.views=[1,2]", "views", (1, 2)),
    ("coi_bias", "study", "prlearn.coi.study.StudyConfig", "study.grow_px=4", "grow_px", 4),
])
def test_a_task_setting_defaults_to_its_dataclass_and_takes_overrides(task, key, schema, override, field, value):
    import importlib

    from prlearn.schema import build, defaults_of

    module, name = schema.rsplit(".", 1)
    cls = getattr(importlib.import_module(module), name)
    assert composed(task)[key] == defaults_of(cls(), drop=("test",))
    assert getattr(build(cls, composed(task, override)[key], key), field) == value


def test_track_evaluation_is_configured_by_the_tracks_group():
    cfg = composed("train", "experiment=smoke", "tracks.frames=6", "tracks.spin_rate_deg_s=[1,2]")
    tracks = eval_settings(cfg).tracks
    assert tracks.known.tracks.frames == tracks.novel.tracks.frames == 6
    assert tracks.known.tracks.spin_rate_deg_s == (1.0, 2.0)
    assert tracks.known.name == "smoke_tracks" and tracks.novel.catalog_path == "novel"
    assert tracks.known.camera == eval_settings(cfg).test.camera and tracks.known.sensors == eval_settings(cfg).test.sensors
    assert tracks.known.seed not in {eval_settings(cfg).test.seed, tracks.novel.seed}
    assert eval_settings(composed("train", "experiment=smoke", "tracks.enabled=false")).tracks is None
    without_group = {k: v for k, v in cfg.items() if k != "tracks"}  # a run config without the group: its defaults
    assert eval_settings(without_group).tracks.config.frames == 20


def test_a_bad_tracks_setting_is_a_one_line_error_naming_it():
    with pytest.raises(PrlearnError, match="tracks.frames_reported"):
        eval_settings(composed("train", "experiment=smoke", "tracks.frames_reported=9"))
    with pytest.raises(PrlearnError, match="tracks.phase_rate_deg_s"):
        eval_settings(composed("train", "experiment=smoke", "tracks.phase_rate_deg_s=20"))  # 60 deg in 3 s
    with pytest.raises(PrlearnError, match="tracks.novelty_score"):
        eval_settings(composed("train", "experiment=smoke", "tracks.novelty_score=magic"))
