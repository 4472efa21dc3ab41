"""Streamed training views: deterministic, resumable, disjoint across ranks and workers, lit, sensors in range,
and a network trained on them learns; a view pool reuses the stream's first batches, each image once a pass."""

import dataclasses
import zlib

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from prlearn.errors import PrlearnError
from prlearn.learn.stream import StreamDataModule, StreamedViews, StreamSettings, ViewPool, rank_batches, view_seed, worker_blocks
from prlearn.render.sensor import SENSOR_STREAM, SensorRanges
from prlearn.render.store import to_unit

SETTINGS = StreamSettings(views_per_object=2, sensor_draws=2, batches_per_epoch=6, batches_per_block=2, spp=2)


@pytest.fixture
def stream_spec(tiny_spec):
    return tiny_spec(name="streamed")


def test_two_streams_with_one_seed_give_identical_batches_and_another_seed_others(stream_spec):
    a, b = StreamedViews(stream_spec, 1, SETTINGS, seed=3), StreamedViews(stream_spec, 1, SETTINGS, seed=3)
    first, second = list(a), list(b)
    assert len(first) == SETTINGS.batches_per_epoch and first[0][0].shape == (2 * 2 * 2, 1, 24, 24)
    for (x, y), (u, v) in zip(first, second):
        assert torch.equal(x, u) and torch.equal(y, v)
    other = next(iter(StreamedViews(stream_spec, 1, SETTINGS, seed=4)))
    assert not torch.equal(other[0], first[0][0])
    assert first[0][1].tolist() == [0] * 4 + [1] * 4  # objects in label order, views x sensor draws each


def test_every_epoch_has_new_views_and_a_resumed_epoch_continues_the_stream_exactly(stream_spec):
    stream = StreamedViews(stream_spec, 0, SETTINGS, seed=0)
    epoch0 = list(stream)
    stream.epoch = 1
    epoch1 = list(stream)
    assert not any(torch.equal(x, u) for (x, _), (u, _) in zip(epoch0, epoch1))
    resumed = StreamedViews(stream_spec, 0, SETTINGS, seed=0)  # a fresh process, told the checkpoint's epoch
    resumed.epoch = 1
    assert all(torch.equal(x, u) for (x, _), (u, _) in zip(epoch1, resumed))
    assert torch.equal(resumed.batch(SETTINGS.batches_per_epoch + 3)[0], epoch1[3][0])  # batch g alone = in its block


def test_views_take_the_shape_variants_in_turn_and_variant_zero_is_the_catalog_mesh(stream_spec):
    varied = dataclasses.replace(SETTINGS, shape_variants=2, shape_stretch=0.3, shape_warp=0.05)
    first = list(StreamedViews(stream_spec, 1, varied, seed=3))
    again = list(StreamedViews(stream_spec, 1, varied, seed=3))
    assert all(torch.equal(x, u) for (x, _), (u, _) in zip(first, again))
    plain = list(StreamedViews(stream_spec, 1, SETTINGS, seed=3))
    for (x, y), (u, v) in zip(first, plain):  # per object: view 0 (2 sensor draws, variant 0), view 1 (variant 1)
        assert torch.equal(y, v)
        for o in range(2):
            assert torch.equal(x[4 * o:4 * o + 2], u[4 * o:4 * o + 2])
            assert not torch.equal(x[4 * o + 2:4 * o + 4], u[4 * o + 2:4 * o + 4])
    with pytest.raises(PrlearnError, match="stream.shape_stretch"):
        StreamSettings(shape_stretch=0.6)
    with pytest.raises(PrlearnError, match="stream.shape_appendage_width: must be in \\[1, 10\\], got 0.5"):
        StreamSettings(shape_appendage_width=0.5)
    with pytest.raises(PrlearnError, match="stream.shape_appendage_stowed: must be in \\[0, 1\\), got 1.0"):
        StreamSettings(shape_appendage_stowed=1.0)


def test_the_stream_passes_its_appendage_settings_to_the_variants(stream_spec):
    widened = dataclasses.replace(SETTINGS, shape_variants=2, shape_stretch=0.0, shape_warp=0.0,
                                  shape_appendage_width=4.0)
    views = StreamedViews(stream_spec, 1, widened, seed=3)
    views._setup()
    voyager, varied = views.shapes["voyager"]
    plain = StreamedViews(stream_spec, 1, dataclasses.replace(widened, shape_appendage_width=1.0), seed=3)
    plain._setup()
    def shape(obj):  # the vertices up to the variant's re-centring
        return obj.mesh.vertices - obj.mesh.vertices.mean(axis=0)

    assert np.allclose(shape(plain.shapes["voyager"][1]), shape(voyager), atol=1e-6)  # no change asked
    assert varied.mesh.faces.shape == voyager.mesh.faces.shape
    assert not np.allclose(shape(varied), shape(voyager), atol=1e-3)  # its booms widened


def test_ranks_and_workers_draw_disjoint_batches_that_cover_the_epoch():
    for world in (1, 2, 3):
        for workers in (1, 2, 4):
            drawn = [g for r in range(world) for w in range(workers)
                     for block in worker_blocks(rank_batches(2, 10, r, world), 3, w, workers) for g in block]
            assert sorted(drawn) == list(range(20, 30))  # every batch of epoch 2 once
    assert view_seed(0, 1, 5, "dawn", 0) != view_seed(0, 1, 5, "dawn", 1) != view_seed(0, 1, 6, "dawn", 0)


def test_dataloader_workers_split_the_stream_without_repeating_a_batch(stream_spec):
    stream = StreamedViews(stream_spec, 0, SETTINGS, seed=0)
    alone = {tuple(x.flatten()[:50].tolist()) for x, _ in stream}
    loader = DataLoader(StreamedViews(stream_spec, 0, SETTINGS, seed=0), batch_size=None, num_workers=2,
                        multiprocessing_context="spawn")
    parallel = [tuple(x.flatten()[:50].tolist()) for x, _ in loader]
    assert len(parallel) == len(set(parallel)) == SETTINGS.batches_per_epoch and set(parallel) == alone


def test_no_streamed_view_is_without_a_lit_surface(tiny_spec):
    spec = tiny_spec(name="dark", objects=("dawn",), bins=tiny_spec().bins[:1] + (_high_phase_bin(),))
    stream = StreamedViews(spec, 1, StreamSettings(views_per_object=40, batches_per_block=1, spp=2), seed=0)
    stream._setup()
    radiance, seeds = stream._lit_views(stream.objects[0], range(0, 1))
    assert (radiance.reshape(40, -1).max(axis=1) > 0).all()
    assert stream.resampled > 0  # Dawn at 104-138 deg phase: some views see no lit surface and were redrawn
    assert len(set(seeds.tolist())) == 40


def _high_phase_bin():
    from prlearn.geometry.phase import PhaseBin

    return PhaseBin(1, (104.0, 138.0), (108.0, 134.0))


def test_sensor_draws_stay_in_their_ranges_and_follow_the_views_seed():
    ranges = SensorRanges(psf_sigma_px=(0.5, 2.0), read_noise_e=(10.0, 50.0), peak_fraction=(0.2, 0.9),
                          bias_dn=(80.0, 120.0), background_e=(0.0, 20.0))
    radiance = np.zeros((30, 24, 24), dtype=np.float32)
    radiance[:, 8:16, 9:15] = 1.0
    seeds = np.arange(30, dtype=np.uint64) * 7919
    images, drawn = ranges.images(radiance, seeds, 3)
    assert images.shape == (90, 24, 24) and images.dtype == np.uint16
    for name, values in drawn.items():
        lo, hi = getattr(ranges, name)
        assert values.shape == (90,) and lo <= values.min() and values.max() <= hi, name
    again, _ = ranges.images(radiance[5:6], seeds[5:6], 3)  # one view alone: the same three images
    assert np.array_equal(again, images[15:18])
    peak_dn = images.reshape(90, -1).max(axis=1) - drawn["bias_dn"]
    assert np.corrcoef(peak_dn, drawn["peak_fraction"])[0, 1] > 0.95  # auto exposure puts the peak there
    with pytest.raises(PrlearnError, match="stream.sensors.read_noise_e"):
        SensorRanges(read_noise_e=(10.0, 5.0))


def test_stored_sensors_show_each_view_through_the_datasets_settings_in_order(stream_spec):
    """sensor_source=stored: view i's images i * 2 + d are the dataset's sensor d (crisp, blurry) applied to its
    radiance, with the noise Generator the module docstring names; nothing drawn from the ranges."""
    settings = dataclasses.replace(SETTINGS, sensor_source="stored")
    stream = StreamedViews(stream_spec, 0, settings, seed=2)
    images, labels = stream.views_block(range(0, 1))
    assert images.shape == (1, 2 * 2 * 2, 1, 24, 24) and labels[0].tolist() == [0] * 4 + [1] * 4
    radiance, seeds = stream._lit_views(stream.objects[0], range(0, 1))
    for d, sensor in enumerate(stream_spec.sensors):
        rngs = [np.random.default_rng([int(s), SENSOR_STREAM, zlib.crc32(sensor.name.encode())]) for s in seeds]
        expected = torch.from_numpy(to_unit(sensor.apply(radiance, rngs)))
        assert torch.equal(images[0, d:4:2, 0], expected), sensor.name
    assert torch.equal(images, StreamedViews(stream_spec, 0, settings, seed=2).views_block(range(0, 1))[0])
    with pytest.raises(PrlearnError, match="stream.sensor_draws"):
        StreamedViews(stream_spec, 0, dataclasses.replace(settings, sensor_draws=3), seed=2)
    with pytest.raises(PrlearnError, match="stream.sensor_source"):
        StreamSettings(sensor_source="drawn")


def test_mixed_sensors_show_each_view_through_one_stored_setting_then_drawn_ones(stream_spec):
    """sensor_source=mixed: view j of a batch is first seen through the dataset's setting j mod 2 (crisp, blurry in
    turn) with the stored noise seeding, then through sensor_draws - 1 sensors drawn from the ranges."""
    settings = dataclasses.replace(SETTINGS, sensor_source="mixed", sensor_draws=3)
    stream = StreamedViews(stream_spec, 0, settings, seed=2)
    images, _ = stream.views_block(range(0, 1))
    assert images.shape == (1, 2 * 2 * 3, 1, 24, 24)
    radiance, seeds = stream._lit_views(stream.objects[0], range(0, 1))
    for j, sensor in enumerate(stream_spec.sensors):  # the object's two views: crisp, then blurry
        rng = np.random.default_rng([int(seeds[j]), SENSOR_STREAM, zlib.crc32(sensor.name.encode())])
        expected = torch.from_numpy(to_unit(sensor.apply(radiance[j:j + 1], [rng])))[0]
        assert torch.equal(images[0, 3 * j, 0], expected), sensor.name
    drawn = torch.from_numpy(to_unit(settings.sensors.images(radiance, seeds, 2)[0]))
    assert torch.equal(images[0, [1, 2, 4, 5], 0], drawn)
    assert torch.equal(images, StreamedViews(stream_spec, 0, settings, seed=2).views_block(range(0, 1))[0])
    with pytest.raises(PrlearnError, match="stream.sensor_draws"):
        StreamedViews(stream_spec, 0, dataclasses.replace(settings, sensor_draws=1), seed=2)


def test_resuming_with_other_stream_settings_is_refused(stream_spec, dataset):
    module = StreamDataModule(stream_spec, dataset, 0, SETTINGS, ("crisp",))
    state = module.state_dict()
    StreamDataModule(stream_spec, dataset, 0, SETTINGS, ("crisp",)).load_state_dict(state)
    other = StreamDataModule(stream_spec, dataset, 0, StreamSettings(spp=8), ("crisp",))
    with pytest.raises(PrlearnError, match="stream: the checkpoint was trained on the stream"):
        other.load_state_dict(state)
    older = {**state, "stream": {k: v for k, v in state["stream"].items() if k != "shape_variants"}}
    module.load_state_dict(older)  # a checkpoint from before the setting existed: trained at its default
    varied = StreamDataModule(stream_spec, dataset, 0, dataclasses.replace(SETTINGS, shape_variants=3), ("crisp",))
    with pytest.raises(PrlearnError, match="stream: the checkpoint was trained on the stream"):
        varied.load_state_dict(older)


def test_a_network_trained_on_the_stream_alone_learns(tmp_path):
    """One bin trained on streamed views alone recognises the stored test images of its bin above chance."""
    from prlearn.learn.checkpoints import load_bin_network
    from prlearn.learn.data import load_bin
    from prlearn.learn.model import ModelConfig
    from prlearn.learn.run import checkpoint_path
    from prlearn.render.store import StoredDataset
    from prlearn.tasks.learning import run_train
    from tests.composed import composed

    cfg = composed("train", "experiment=smoke", "data.source=stream", "bin=0", f"paths.renders={tmp_path}/renders",
                   "dataset.name=smoke_eval", "dataset.splits={train:0.0,val:0.5,test:0.5}",
                   "dataset.images_per_object_per_bin=8", "progress=false")
    run = run_train(cfg, tmp_path / "run")
    store = StoredDataset.open(tmp_path / "renders" / "smoke_eval")
    assert not (store.manifest["split"] == "train").any()  # no training PNG was written
    net, _ = load_bin_network(checkpoint_path(run, 0), ModelConfig.from_dict(cfg["model"]), 0)
    test = load_bin(store, 0, "test", ("crisp", "blurry"))
    with torch.no_grad():
        predicted = net(torch.from_numpy(test.unit_images())).argmax(1).numpy()
    assert (predicted == test.labels).mean() > 2.0 / 6  # chance is 1/6


def test_the_data_module_streams_the_epoch_the_trainer_is_at(stream_spec, dataset):
    """A fit resumed from a checkpoint at epoch e (the trainer's current_epoch) draws epoch e's batches."""
    from types import SimpleNamespace

    module = StreamDataModule(stream_spec, dataset, 0, SETTINGS, ("crisp",))
    module.setup()
    module.trainer = SimpleNamespace(current_epoch=3, global_rank=0, world_size=1)
    first = next(iter(module.train_dataloader()))
    expected = StreamedViews(stream_spec, 0, SETTINGS, seed=0).batch(3 * SETTINGS.batches_per_epoch)
    assert torch.equal(first[0], expected[0]) and module.train_images_per_epoch == 6 * 2 * 2 * 2


def _rows(images: torch.Tensor) -> list[tuple]:
    return [tuple(x.flatten().tolist()) for x in images]


def test_a_pool_trains_on_the_streams_first_batches_each_image_once_a_pass_and_resumes_exactly(stream_spec):
    settings = StreamSettings(views_per_object=2, sensor_draws=2, batches_per_epoch=3, batches_per_block=2, spp=2,
                              pool_batches=2)
    stream = StreamedViews(stream_spec, 0, settings, seed=0)
    rendered = _rows(torch.cat([x for x, _ in stream.block(range(0, 2))]))  # the stream's batches 0 and 1
    pool = ViewPool(StreamedViews(stream_spec, 0, settings, seed=0))
    seen = []
    for epoch in range(2):  # 2 epochs x 3 batches of 8 = 48 images = 3 passes over the pool's 16
        pool.epoch = epoch
        batches = list(pool)
        assert len(batches) == 3 and all(x.shape == (8, 1, 24, 24) for x, _ in batches)
        seen += [(row, label) for x, y in batches for row, label in zip(_rows(x), y.tolist())]
    for k in range(3):
        one_pass = seen[16 * k:16 * (k + 1)]
        assert sorted(row for row, _ in one_pass) == sorted(rendered)  # every pool image once in each pass
    assert seen[:16] != seen[16:32]  # each pass in its own order
    resumed = ViewPool(StreamedViews(stream_spec, 0, settings, seed=0))  # a fresh process at epoch 1
    resumed.epoch = 1
    assert [row for x, _ in resumed for row in _rows(x)] == [row for row, _ in seen[24:]]


def test_a_pool_of_several_blocks_holds_the_streams_batches_in_order(stream_spec):
    """Blocks of 2 batches and a last one of 1, filled into the pool's tensors in place: images and labels are the
    stream's batches 0-2, row for row."""
    settings = StreamSettings(views_per_object=1, sensor_draws=2, batches_per_epoch=3, batches_per_block=2, spp=2,
                              pool_batches=3)
    stream = StreamedViews(stream_spec, 0, settings, seed=0)
    blocks = [stream.views_block(range(0, 2)), stream.views_block(range(2, 3))]
    pool = ViewPool(StreamedViews(stream_spec, 0, settings, seed=0))
    pool.build()
    assert torch.equal(pool.images, torch.cat([x.reshape(-1, *x.shape[2:]) for x, _ in blocks]))
    assert torch.equal(pool.labels, torch.cat([y.reshape(-1) for _, y in blocks]))


def test_ranks_pool_disjoint_shares_of_the_stream(stream_spec):
    settings = StreamSettings(views_per_object=1, sensor_draws=1, batches_per_epoch=2, batches_per_block=2, spp=2,
                              pool_batches=4)
    shares = [ViewPool(StreamedViews(stream_spec, 0, settings, seed=0, rank=r, world=2)) for r in range(2)]
    for pool in shares:
        pool.build()
    assert [list(p.batches) for p in shares] == [[0, 2], [1, 3]]
    assert not set(_rows(shares[0].images)) & set(_rows(shares[1].images))
    with pytest.raises(PrlearnError, match="stream.pool_batches: 1 leaves rank 1 of 2 no batch"):
        ViewPool(StreamedViews(stream_spec, 0, StreamSettings(pool_batches=1), seed=0, rank=1, world=2))


def test_the_data_module_trains_on_the_pool_when_asked(stream_spec, dataset):
    from types import SimpleNamespace

    settings = StreamSettings(views_per_object=1, sensor_draws=2, batches_per_epoch=4, batches_per_block=2, spp=2,
                              pool_batches=2)
    module = StreamDataModule(stream_spec, dataset, 0, settings, ("crisp",), num_workers=2)
    module.setup()
    module.trainer = SimpleNamespace(current_epoch=1, global_rank=0, world_size=1)
    loader = module.train_dataloader()
    assert loader.num_workers == 0 and isinstance(loader.dataset, ViewPool)
    pooled = {row for x, _ in loader for row in _rows(x)}
    assert pooled == set(_rows(torch.cat([x for x, _ in StreamedViews(stream_spec, 0, settings).block(range(2))])))


def test_a_pool_stops_rendering_at_the_next_block_once_the_run_is_terminated(stream_spec):
    """A SIGTERM (Lightning's flag) while the pool renders stops it before the next block, not after the whole pool."""
    from lightning.pytorch.utilities.exceptions import SIGTERMException

    settings = StreamSettings(views_per_object=2, sensor_draws=1, batches_per_epoch=2, batches_per_block=1, spp=2,
                              pool_batches=3)
    asked = []
    pool = ViewPool(StreamedViews(stream_spec, 0, settings, seed=0), interrupted=lambda: asked.append(1) or len(asked) > 1)
    with pytest.raises(SIGTERMException, match=r"bin 0: terminated while its view pool was rendered \(1 of 3 batches\)"):
        pool.build()
    assert len(asked) == 2 and pool.images is None  # one block rendered, then stopped; nothing half-built is kept
    whole = ViewPool(StreamedViews(stream_spec, 0, settings, seed=0))
    whole.build()
    assert len(whole.labels) == 3 * len(next(iter(StreamedViews(stream_spec, 0, settings, seed=0)))[1])


def test_the_stream_renders_a_user_catalogs_meshes(stream_spec, tmp_path):
    """``catalog.path`` with a built-in's name replaced (as a user with their target's own model trains): that
    object's streamed views show the user's mesh, the other object's are the built-in's, view for view."""
    import trimesh

    trimesh.creation.box([500.0, 120.0, 80.0]).export(tmp_path / "bar.stl")  # a bar, nothing like Bennu's top
    (tmp_path / "mine.yaml").write_text("objects:\n  - {name: bennu, kind: asteroid, mesh: bar.stl}\n")
    mine = dataclasses.replace(stream_spec, catalog_path=str(tmp_path / "mine.yaml"))
    (x, y), (u, v) = (next(iter(StreamedViews(spec, 1, SETTINGS, seed=3))) for spec in (stream_spec, mine))
    assert torch.equal(y, v) and y.tolist() == [0] * 4 + [1] * 4  # voyager, then bennu
    assert torch.equal(x[:4], u[:4])  # voyager: the built-in in both
    assert not torch.equal(x[4:], u[4:])  # bennu: the user's bar
