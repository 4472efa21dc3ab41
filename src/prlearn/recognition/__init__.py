"""Recognise images with a trained run: :class:`Recognizer` (one image or a batch: name or unknown, calibrated
probabilities, the reason when there is no answer) and :class:`Track` (frames fused into one identity).

Needs NumPy and either torch (a run folder) or onnxruntime alone (an exported ``recognizer.onnx``); no Lightning,
Hydra, Mitsuba or matplotlib.
"""

from prlearn.recognition.recognizer import Recognition, Recognizer
from prlearn.recognition.track import Track

__all__ = ["Recognition", "Recognizer", "Track"]
