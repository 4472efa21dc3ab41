"""Reading rendered datasets for training: labels, splits, RAM or lazy, and one-line errors on bad input."""

import pytest
import torch

from prlearn.errors import PrlearnError
from prlearn.learn.data import RecognitionDataModule, load_bin
from prlearn.render.store import StoredDataset


def test_bin_images_hold_both_sensors_with_labels_in_class_order(dataset):
    assert StoredDataset.open(dataset).manifest.class_names() == ("voyager", "bennu")  # catalog order, labels 0..C-1 of the network
    data = load_bin(dataset, 1, "train", ("crisp", "blurry"))
    assert len(data) == 2 * 2 * 2  # 2 objects x 2 train images x 2 sensors
    assert set(data.labels) == {0, 1} and set(data.sensors) == {"crisp", "blurry"} and set(data.bins) == {1}
    image, label = data[0]
    assert image.shape == (1, 24, 24) and image.dtype == torch.float32 and 0.0 <= image.min() <= image.max() <= 1.0


def test_lazy_and_in_memory_reading_agree(dataset):
    eager = load_bin(dataset, 0, "test", ("crisp",), in_memory=True)
    lazy = load_bin(dataset, 0, "test", ("crisp",), in_memory=False)
    assert eager.images is not None and lazy.images is None
    assert torch.equal(eager.tensors()[0], lazy.tensors()[0])


@pytest.mark.parametrize("in_memory", [True, False])
def test_a_batch_read_in_one_piece_equals_the_items_read_one_by_one(dataset, in_memory):
    data = load_bin(dataset, 0, "train", ("crisp", "blurry"), in_memory=in_memory)
    rows = [5, 0, 3, 3]
    images, labels = data.__getitems__(rows)
    assert torch.equal(images, torch.stack([data[i][0] for i in rows]))
    assert labels.tolist() == [data[i][1] for i in rows]


def test_concatenated_items_keep_their_images_and_metadata(dataset):
    train, test = (load_bin(dataset, 0, split, ("crisp",), in_memory=True) for split in ("train", "test"))
    lazy_test = load_bin(dataset, 0, "test", ("crisp",), in_memory=False)
    for other in (test, lazy_test):
        both = train.concat(other)
        assert len(both) == len(train) + len(other) and (both.images is None) == (other.images is None)
        assert torch.equal(both[len(train)][0], test[0][0]) and torch.equal(both[0][0], train[0][0])
        assert list(both.objects) == list(train.objects) + list(other.objects)


def test_objects_outside_the_classes_get_label_minus_one(dataset):
    data = load_bin(dataset, 0, "test", ("crisp",), classes=("bennu",))
    assert set(data.labels[data.objects == "voyager"]) == {-1} and set(data.labels[data.objects == "bennu"]) == {0}


def test_datamodule_splits(dataset):
    dm = RecognitionDataModule(dataset, 0, batch_size=3)
    dm.setup()
    assert {k: len(v) for k, v in dm.splits.items()} == {"train": 8, "val": 4}
    images, labels = next(iter(dm.train_dataloader()))
    assert images.shape == (3, 1, 24, 24) and labels.dtype == torch.int64


def test_missing_image_file_is_named(dataset):
    victim = next((dataset / "blurry").rglob("*_b0_train_*.png"))
    victim.unlink()
    with pytest.raises(PrlearnError, match=f"1 image file\\(s\\) .* missing, first: .*{victim.name}"):
        load_bin(dataset, 0, "train", ("crisp", "blurry"))


@pytest.mark.parametrize("in_memory", [True, False])
def test_corrupted_image_is_reported_by_name_before_training(dataset, in_memory):
    victim = next((dataset / "crisp").rglob("*_b0_train_*.png"))
    victim.write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with pytest.raises(PrlearnError, match=f"1 unreadable image\\(s\\), first: .*{victim.name}"):
        load_bin(dataset, 0, "train", ("crisp",), in_memory=in_memory)


def test_unknown_sensor_folder(dataset):
    with pytest.raises(PrlearnError, match="no 'infrared' sensor folder"):
        load_bin(dataset, 0, "train", ("infrared",))
