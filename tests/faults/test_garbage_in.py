"""Garbage in, flagged out: the recognisers (PyTorch, per-bin ONNX and combined ONNX alike) answer NaN logits, never
a confident class, for images with non-finite or out-of-range pixels, blank or constant frames, and phases outside
every bin; valid images in the same batch keep their logits."""

from __future__ import annotations

import numpy as np
import onnxruntime as ort
import pytest
import torch

from prlearn.errors import PrlearnError
from prlearn.geometry.phase import SEED_BINS
from prlearn.learn import FiveConvNet, ModelConfig, PhaseBinnedRecognizer
from prlearn.learn.export import export_recognizer

SIZE = 32


def _image(seed: int = 0, peak: float = 0.6, size: int = SIZE) -> np.ndarray:
    """A plausible stored image / 65535: bias 100 DN, a Gaussian blob of ``peak``, read noise 20 DN."""
    rng = np.random.default_rng(seed)
    v, u = np.mgrid[0:size, 0:size]
    blob = peak * np.exp(-((u - 15.3) ** 2 + (v - 16.8) ** 2) / (2 * 3.0**2))
    return np.clip(100 / 65535 + blob + rng.normal(0, 20 / 65535, (size, size)), 0, 1).astype(np.float32)


def _garbage(kind: str) -> np.ndarray:
    image = _image(1)
    if kind == "one NaN pixel":
        image[3, 4] = np.nan
    elif kind == "all NaN":
        image[:] = np.nan
    elif kind == "+inf pixel":
        image[10, 10] = np.inf
    elif kind == "-inf pixel":
        image[0, 0] = -np.inf
    elif kind == "blank":
        image[:] = 0.0
    elif kind == "constant 0.5":
        image[:] = 0.5
    elif kind == "constant 1":
        image[:] = 1.0
    elif kind == "bias only":
        image[:] = 100 / 65535
    elif kind == "negative pixel":
        image[5, 5] = -0.2
    elif kind == "above full scale":
        image[16, 16] = 1.5
    elif kind == "8-bit scale":
        image *= 255.0
    elif kind == "16-bit scale":
        image *= 65535.0
    return image


GARBAGE = ["one NaN pixel", "all NaN", "+inf pixel", "-inf pixel", "blank", "constant 0.5", "constant 1", "bias only",
           "negative pixel", "above full scale", "8-bit scale", "16-bit scale"]
BAD_PHASES = [float("nan"), float("inf"), -float("inf"), -5.0, 134.5, 180.0, 1e9]


def tiny_recognizer(noise_floor: float = 0.0) -> PhaseBinnedRecognizer:
    """Five untrained tiny bin networks (3 classes) behind the seed's phase bins."""
    torch.manual_seed(0)
    config = ModelConfig(channels=(4, 4, 8, 8, 8), fc=(16, 16, 16), num_classes=3, head_pool=2,
                         noise_floor=noise_floor)
    nets = [FiveConvNet(config).eval() for _ in SEED_BINS]
    return PhaseBinnedRecognizer(nets, SEED_BINS, ("a", "b", "c")).eval()


def export_tiny(out, noise_floor: float = 0.0):
    """``tiny_recognizer`` exported to ``out`` (bin<k>.onnx, recognizer.onnx); returns ``out``."""
    images = np.stack([_image(s) for s in range(4)])[:, None]
    export_recognizer(tiny_recognizer(noise_floor), out, images, np.array([10.0, 40.0, 70.0, 120.0], np.float32))
    return out


@pytest.fixture(scope="module")
def recognizer() -> PhaseBinnedRecognizer:
    return tiny_recognizer()


@pytest.fixture(scope="module")
def onnx_dir(tmp_path_factory):
    return export_tiny(tmp_path_factory.mktemp("onnx"))


def _batch(kind: str) -> np.ndarray:
    """[good, garbage, good] so a flag cannot leak across the batch."""
    return np.stack([_image(2), _garbage(kind), _image(3)])[:, None]


def _assert_flagged(logits: np.ndarray, bad_rows: list[int]) -> None:
    assert logits.shape[0] == 3
    for i in range(3):
        assert np.isnan(logits[i]).all() if i in bad_rows else np.isfinite(logits[i]).all(), i


@pytest.mark.parametrize("kind", GARBAGE)
def test_pytorch_recognizer_flags_garbage_images(recognizer, kind):
    with torch.no_grad():
        logits = recognizer(torch.from_numpy(_batch(kind)), torch.full((3,), 40.0)).numpy()
    _assert_flagged(logits, [1])


@pytest.mark.parametrize("kind", GARBAGE)
def test_combined_onnx_flags_garbage_images(onnx_dir, kind):
    session = ort.InferenceSession(str(onnx_dir / "recognizer.onnx"), providers=["CPUExecutionProvider"])
    logits = session.run(["logits"], {"image": _batch(kind), "phase_deg": np.full(3, 40.0, np.float32)})[0]
    _assert_flagged(logits, [1])


@pytest.mark.parametrize("kind", GARBAGE)
def test_single_bin_onnx_flags_garbage_images(onnx_dir, kind):
    session = ort.InferenceSession(str(onnx_dir / "bin2.onnx"), providers=["CPUExecutionProvider"])
    _assert_flagged(session.run(["logits"], {"image": _batch(kind)})[0], [1])


@pytest.mark.parametrize("size", [32, 64, 256])
def test_with_a_noise_floor_a_frame_of_sky_alone_is_flagged_and_a_faint_object_is_not(tmp_path, size):
    """model.noise_floor: a frame of bias and read noise alone (its brightest pixel about 3-5 sigma above the sky's mean) is
    NaN through PyTorch at every frame size and through both ONNX graphs (exported for 32 px frames); an object
    peaking 10 sigma above the sky keeps its logits. (Without the floor no sky sigma is measured, and only the 16 DN
    contrast applies.)"""
    sky = [_image(s, peak=0.0, size=size) for s in range(10, 14)]
    faint = _image(20, peak=200 / 65535, size=size)
    images = np.stack([_image(2, size=size), *sky, faint])[:, None]
    bad = list(range(1, 1 + len(sky)))
    recognizer = tiny_recognizer(noise_floor=3.0)
    with torch.no_grad():
        logits = recognizer(torch.from_numpy(images), torch.full((len(images),), 40.0)).numpy()
    outputs = [logits]
    if size == SIZE:
        onnx = export_tiny(tmp_path, noise_floor=3.0)
        combined = ort.InferenceSession(str(onnx / "recognizer.onnx"), providers=["CPUExecutionProvider"])
        single = ort.InferenceSession(str(onnx / "bin2.onnx"), providers=["CPUExecutionProvider"])
        phase = np.full(len(images), 40.0, np.float32)
        outputs += [combined.run(["logits"], {"image": images, "phase_deg": phase})[0],
                    single.run(["logits"], {"image": images})[0]]
    for out in outputs:
        for i in range(len(images)):
            assert np.isnan(out[i]).all() if i in bad else np.isfinite(out[i]).all(), i
    with torch.no_grad():
        plain = tiny_recognizer()(torch.from_numpy(images), torch.full((len(images),), 40.0)).numpy()
    assert np.isfinite(plain).all()


@pytest.mark.parametrize("phase", BAD_PHASES)
def test_combined_onnx_gives_nan_for_a_phase_outside_every_bin(onnx_dir, phase):
    session = ort.InferenceSession(str(onnx_dir / "recognizer.onnx"), providers=["CPUExecutionProvider"])
    images = np.stack([_image(s) for s in range(3)])[:, None]
    logits = session.run(["logits"], {"image": images, "phase_deg": np.array([40.0, phase, 100.0], np.float32)})[0]
    _assert_flagged(logits, [1])


@pytest.mark.parametrize("phase", BAD_PHASES)
def test_pytorch_recognizer_names_a_phase_outside_every_bin(recognizer, phase):
    images = torch.from_numpy(np.stack([_image(s) for s in range(2)])[:, None])
    with pytest.raises(PrlearnError, match="^phase_deg: .* is outside every operational bin"):
        recognizer(images, torch.tensor([40.0, phase]))


REASON = {"one NaN pixel": "non-finite", "all NaN": "non-finite", "+inf pixel": "non-finite", "-inf pixel": "non-finite",
          "blank": "blank", "constant 0.5": "blank", "constant 1": "blank", "bias only": "blank",
          "negative pixel": "out of range", "above full scale": "out of range", "8-bit scale": "out of range",
          "16-bit scale": "out of range"}


@pytest.mark.parametrize("backend", ["torch", "onnx"])
def test_the_recognizer_names_why_garbage_has_no_answer(recognizer, onnx_dir, backend):
    from prlearn.learn.backends import OnnxBackend, TorchBackend
    from prlearn.recognition import Recognizer

    engine = TorchBackend(recognizer, "tiny") if backend == "torch" else OnnxBackend.load(onnx_dir / "recognizer.onnx")
    door = Recognizer(engine)
    images = np.stack([_image(2), *(_garbage(k) for k in GARBAGE), _image(2), _image(3)])
    phases = np.array([40.0] * (len(GARBAGE) + 1) + [float("nan"), 170.0])
    answers = door.recognize(images, phases)
    assert answers[0].reason is None and answers[0].name in ("a", "b", "c")
    assert [a.reason for a in answers[1:-2]] == [REASON[k] for k in GARBAGE]
    assert [a.reason for a in answers[-2:]] == ["phase outside every bin"] * 2
    assert all(a.name is None and a.bin is None or a.reason != "phase outside every bin" for a in answers)


def test_a_phase_per_image_is_required_not_broadcast(recognizer, onnx_dir):
    from prlearn.learn.evaluation import onnx_predictor

    images = np.stack([_image(s) for s in range(3)])[:, None]
    with pytest.raises(PrlearnError, match=r"^phase_deg: shape \(2,\) for images of shape \(3, 1, 32, 32\)"):
        recognizer(torch.from_numpy(images), torch.tensor([40.0, 40.0]))
    predict = onnx_predictor(onnx_dir / "recognizer.onnx")
    with pytest.raises(PrlearnError, match=r"^phase_deg: shape \(1,\) for 3 images"):
        predict(images, np.array([40.0], np.float32))
