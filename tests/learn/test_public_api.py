"""prlearn.learn's public API loads with torch alone and brings back a trained run's recogniser."""

import subprocess
import sys

import torch

HEAVY = ("mitsuba", "drjit", "lightning", "pytorch_lightning", "matplotlib", "trimesh", "hydra")


def test_the_recogniser_api_imports_with_torch_alone():
    code = ("import sys, prlearn.learn; from prlearn.learn import FiveConvNet, load_recognizer, MemberMean, PhaseBinnedRecognizer; "
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def test_load_recognizer_gives_the_trained_networks_weights(tmp_path):
    """A checkpoint written by training (a LightningModule's state) loads into the torch-only network."""
    from prlearn.geometry.phase import SEED_BINS
    from prlearn.learn import ModelConfig, load_recognizer
    from prlearn.learn.module import RecognizerModule
    from prlearn.learn.run import checkpoint_path, done_path, save_run_config
    from prlearn.schema import defaults_of

    model = ModelConfig(channels=(4, 4, 8, 8, 8), fc=(8, 8, 8), num_classes=2)
    bins = SEED_BINS[:2]
    save_run_config(tmp_path, {"bins": [defaults_of(b, drop=("index",)) for b in bins], "model": model.as_dict(),
                               "routing": "operational"})
    modules = []
    for k in range(2):
        torch.manual_seed(k)
        module = RecognizerModule(model.as_dict(), {}, ["a", "b"], k).eval()
        path = checkpoint_path(tmp_path, k)
        path.parent.mkdir(parents=True)
        torch.save({"hyper_parameters": dict(module.hparams), "state_dict": module.state_dict()}, path)
        done_path(tmp_path, k).write_text("{}")
        modules.append(module)
    recognizer = load_recognizer(tmp_path)
    images = torch.rand(3, 1, 32, 32) * 0.01
    images[:, :, 12:20, 10:22] += 0.5
    phase = torch.tensor([10.0, 40.0, 50.0])
    with torch.no_grad():
        expected = torch.stack([modules[0](images[:1])[0], modules[1](images[1:2])[0], modules[1](images[2:])[0]])
        assert torch.allclose(recognizer(images, phase), expected, atol=1e-6)
    assert recognizer.class_names == ("a", "b") and recognizer.routing == "operational"
