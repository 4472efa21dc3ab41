"""Outlier exposure: the uniform-target loss, outlier images in the training set, and the run's outlier dataset."""

import pytest
import torch
import torch.nn.functional as F

from prlearn.config import dataset_spec
from prlearn.config.learning import outlier_spec
from prlearn.errors import PrlearnError
from prlearn.learn.data import RecognitionDataModule
from prlearn.learn.module import RecognizerModule, uniform_cross_entropy
from prlearn.render import render_dataset
from tests.composed import composed

SMALL_NET = {"channels": [4, 4, 8, 8, 8], "fc": [16, 16, 16], "num_classes": 2, "head_pool": 2}


def test_uniform_cross_entropy_is_the_cross_entropy_to_a_uniform_target():
    logits = torch.randn(5, 7, generator=torch.Generator().manual_seed(0))
    expected = F.cross_entropy(logits, torch.full((5, 7), 1 / 7))
    assert uniform_cross_entropy(logits) == pytest.approx(float(expected), rel=1e-6)
    flat = uniform_cross_entropy(torch.zeros(3, 7))
    assert float(flat) == pytest.approx(float(torch.log(torch.tensor(7.0))))  # its minimum: a uniform softmax
    assert float(uniform_cross_entropy(logits)) > float(flat)


@pytest.mark.filterwarnings("ignore:You are trying to `self.log()`")
def test_outliers_add_the_weighted_uniform_loss_and_stay_out_of_the_accuracy():
    module = RecognizerModule(SMALL_NET, {"outlier_weight": 0.5, "label_smoothing": 0.0}, ["a", "b"], 0)
    module.eval()  # batch norm in inference mode: the same logits in both passes below
    images = torch.rand(6, 1, 32, 32, generator=torch.Generator().manual_seed(1))
    labels = torch.tensor([0, 1, -1, 0, -1, 1])
    with torch.no_grad():
        loss = module._step((images, labels), module.train_acc, "train")
        logits = module(images)
    known = labels >= 0
    expected = F.cross_entropy(logits[known], labels[known]) + 0.5 * uniform_cross_entropy(logits[~known])
    assert float(loss) == pytest.approx(float(expected), rel=1e-5)
    assert int(module.train_acc.tp.sum() + module.train_acc.fn.sum()) == 4  # only the known images are scored


def test_negative_outlier_weight_is_a_one_line_error():
    with pytest.raises(PrlearnError, match="optim.outlier_weight"):
        RecognizerModule(SMALL_NET, {"outlier_weight": -1.0}, ["a", "b"], 0)


def test_outlier_images_join_the_training_set_only(tiny_spec):
    known, outliers = tiny_spec(), tiny_spec(name="tiny_outliers", objects=("outlier_satellite_00",),
                                             catalog_path="outliers", split_fractions=(1.0, 0.0, 0.0))
    render_dataset(known, progress=False)
    render_dataset(outliers, progress=False)
    dm = RecognitionDataModule(known.path, 0, batch_size=64, outliers=outliers.path)
    dm.setup()
    assert len(dm.outliers) == 4 * 2 and set(dm.outliers.labels) == {-1}  # 4 views x 2 sensors, none a class
    _, labels = next(iter(dm.train_dataloader()))
    assert (labels == -1).sum() == 8 and (labels >= 0).sum() == len(dm.splits["train"])
    assert (next(iter(dm.val_dataloader()))[1] >= 0).all()


def test_an_outlier_dataset_holding_a_catalog_object_is_refused(tiny_spec):
    known = tiny_spec()
    render_dataset(known, progress=False)
    dm = RecognitionDataModule(known.path, 0, outliers=known.path)
    with pytest.raises(PrlearnError, match="outlier dataset holds catalog object"):
        dm.setup()


def test_the_outlier_dataset_follows_the_run_dataset_and_is_all_training_images():
    cfg = composed("train", "dataset.name=quick", "optim.outlier_weight=0.5",
                   "data.outliers.images_per_object_per_bin=20", "data.outliers.seed=3")
    spec = outlier_spec(cfg)
    assert spec.name == "quick_outliers" and spec.catalog_path == "outliers" and spec.objects == ()
    assert spec.split_fractions == (1.0, 0.0, 0.0) and spec.images_per_object_per_bin == 20 and spec.seed == 3
    assert spec.extent_px == dataset_spec(cfg).extent_px and spec.camera == dataset_spec(cfg).camera
    assert outlier_spec({**cfg, "optim": {"outlier_weight": 0.0}}) is None


def test_outlier_weight_without_an_outlier_dataset_is_a_one_line_error():
    with pytest.raises(PrlearnError, match="needs data.outliers"):
        outlier_spec({**composed("train", "optim.outlier_weight=0.5"), "data": {}})
