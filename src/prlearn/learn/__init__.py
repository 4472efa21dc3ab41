"""The phase-binned CNN recogniser of seed 000 section 3.2: the network, the router and a trained run's loader.

Importable with torch alone (no Lightning, Mitsuba, Dr.Jit or matplotlib)::

    from prlearn.learn import load_recognizer
    recognizer = load_recognizer("outputs/train/quick/RUN")   # bin networks behind the phase router
    logits = recognizer(images, phase_deg)                     # images [N,1,H,W] = uint16 / 65535, phase [N] deg
    ensemble = load_recognizer("RUN", members=["RUN2"])        # each bin: the mean of both runs' calibrated logits

Track fusion (``prlearn.learn.fusion``) needs NumPy and SciPy alone, not even torch, so flight
code can fuse the logits of ``recognizer.onnx``: the names below load on first use (PEP 562).
Training (``training``, ``module``, ``data``), evaluation and export are submodules that
load Lightning, Mitsuba and matplotlib when imported.
"""

import importlib

_PUBLIC = {"load_bin_network": "checkpoints", "load_recognizer": "checkpoints", "FiveConvNet": "model",
           "InputNormalization": "model", "MemberMean": "ensemble", "ModelConfig": "model",
           "PhaseBinnedRecognizer": "recognizer", "ROUTINGS": "recognizer", "FusedTrack": "fusion", "TrackFusion": "fusion"}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name not in _PUBLIC:
        raise AttributeError(f"module 'prlearn.learn' has no attribute {name!r}")
    return getattr(importlib.import_module(f"prlearn.learn.{_PUBLIC[name]}"), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC))
