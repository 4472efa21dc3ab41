"""Training on crops made once: with no augmentation, training batches are the network's own crops."""

import lightning as L
import pytest
import torch
from torch.utils.data import DataLoader, TensorDataset

from prlearn.learn.data import CropImages, RecognitionDataModule, load_bin
from prlearn.learn.model import FiveConvNet, ModelConfig
from prlearn.learn.module import RecognizerModule

SMALL_NET = {"channels": [4, 4, 8, 8, 8], "fc": [16, 16, 16], "num_classes": 2, "head_pool": 2,
             "orient": True, "mirror": True, "crop_supersample": 3}
NO_AUGMENT = {"rot90": False, "shift_px": 0, "flux_scale": [1.0, 1.0], "noise_std": 0.0}


def test_classifying_stored_crops_gives_the_logits_of_the_raw_images(dataset):
    net = FiveConvNet(ModelConfig.from_dict(SMALL_NET)).eval()
    data = load_bin(dataset, 0, "train", ("crisp", "blurry"))
    crops = CropImages.of(data, net.normalize, batch_size=3)  # batches of another size than below
    images, labels = data.tensors()
    assert crops.crops.shape == (len(data), 1, 16, 16) and torch.equal(crops.__getitems__([2, 0])[1], labels[[2, 0]])
    with torch.no_grad():
        assert torch.allclose(net.classify(crops.crops), net(images), atol=1e-5)


@pytest.mark.parametrize("augment, on_crops", [(NO_AUGMENT, True), ({**NO_AUGMENT, "noise_std": 0.01}, False)])
def test_a_recipe_without_augmentation_trains_on_crops_and_validates_on_raw_images(dataset, augment, on_crops):
    module = RecognizerModule(SMALL_NET, {"augment": augment}, ["voyager", "bennu"], 0)
    datamodule = RecognitionDataModule(dataset, 0, batch_size=4)
    trainer = L.Trainer(max_epochs=1, accelerator="cpu", logger=False, enable_checkpointing=False,
                        enable_progress_bar=False, enable_model_summary=False)
    trainer.fit(module, datamodule=datamodule)
    assert module._train_on_crops is on_crops and (datamodule.normalize is not None) is on_crops
    train_images, _ = next(iter(datamodule.train_dataloader()))
    assert train_images.shape[-1] == (16 if on_crops else 24)
    assert next(iter(datamodule.val_dataloader()))[0].shape[-1] == 24  # raw, through the whole network
    assert 0.0 <= trainer.callback_metrics["val_acc"] <= 1.0


def test_without_our_data_module_the_module_never_takes_images_for_crops():
    module = RecognizerModule(SMALL_NET, {"augment": NO_AUGMENT}, ["a", "b"], 0)
    data = TensorDataset(torch.rand(4, 1, 24, 24), torch.tensor([0, 1, 0, 1]))
    loader = DataLoader(data, batch_size=2)
    trainer = L.Trainer(max_epochs=1, accelerator="cpu", logger=False, enable_checkpointing=False,
                        enable_progress_bar=False, enable_model_summary=False, limit_val_batches=0)
    trainer.fit(module, train_dataloaders=loader)
    assert module._train_on_crops is False


def test_a_new_normalisation_remakes_the_crops(dataset):
    datamodule = RecognitionDataModule(dataset, 0, batch_size=4)
    datamodule.setup()
    for size in (16, 8):
        datamodule.normalize = FiveConvNet(ModelConfig.from_dict({**SMALL_NET, "input_size": size,
                                                                   "head_pool": size // 8})).normalize
        assert datamodule.train_set().crops.shape[-1] == size
