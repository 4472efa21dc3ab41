"""The phase-binned CNN recogniser of seed 000 section 3.2: the network, the router and a trained run's loader.

Importable with torch alone (no Lightning, Mitsuba, Dr.Jit or matplotlib)::

    from prlearn.learn import load_recognizer
    recognizer = load_recognizer("outputs/train/quick/RUN")   # bin networks behind the phase router
    logits = recognizer(images, phase_deg)                     # images [N,1,H,W] = uint16 / 65535, phase [N] deg

Training (``training``, ``module``, ``data``), evaluation and export are submodules that
load Lightning, Mitsuba and matplotlib when imported.
"""

from prlearn.learn.checkpoints import load_bin_network, load_recognizer
from prlearn.learn.model import FiveConvNet, InputNormalization, ModelConfig
from prlearn.learn.recognizer import ROUTINGS, PhaseBinnedRecognizer

__all__ = ["FiveConvNet", "InputNormalization", "ModelConfig", "PhaseBinnedRecognizer", "ROUTINGS",
           "load_bin_network", "load_recognizer"]
