"""A track: frames of one object as they arrive, fused into one identity (``prlearn.learn.fusion``).

    track = recognizer.track()
    for image, phase in frames:                 # as the camera gives them
        track.update(image, phase)
        if track.decided:
            break
    track.name, track.posterior, track.frames, track.novel

Each frame's calibrated logits add to the track's evidence with the correlation correction the run's evaluation
fitted (equicorrelated or AR(1) frames, ``prlearn.learn.fusion``); the track is decided at the first frame whose
fused posterior reaches the fitted threshold (1 - the evaluation's error rate), as ``scripts/evaluate.py`` scores
its tracks, and the decision holds from then on. Track novelty is the fitted gate: the track's mean score after
exactly the gate's number of fused frames (as it was fitted) against the threshold of the bin of that frame, held
from then on. ``frames`` and ``decided_at`` count fused frames. A frame without evidence
(blank, non-finite, out of range, or at a phase outside every bin) is counted in ``skipped`` and adds nothing.
"""

from __future__ import annotations

import numpy as np

from prlearn.errors import require
from prlearn.learn.fusion import FittedFusion
from prlearn.recognition.recognizer import NO_EVIDENCE, Recognition, Recognizer


class Track:
    """A running track (module docstring); made by :meth:`prlearn.recognition.Recognizer.track`."""

    def __init__(self, recognizer: Recognizer, fit: FittedFusion):
        self._recognizer, self.fit = recognizer, fit
        self._fused = fit.fusion.start()
        self._decision: tuple[int, int] | None = None  # (class, frames) when the posterior first reached the threshold
        self.bin: int | None = None
        self.skipped = 0
        self._novel: bool | None = None

    def update(self, image, phase_deg: float) -> Recognition:
        """Add one frame [H, W] at its phase angle (degrees); returns that frame's own :class:`Recognition`."""
        frame = self._recognizer.recognize(image, phase_deg)
        if isinstance(frame, list):  # a batch of one: [1, H, W] or [1, 1, H, W]
            require(len(frame) == 1, f"track: update takes one frame, got {len(frame)}")
            frame = frame[0]
        return self.add(frame)

    def add(self, frame: Recognition) -> Recognition:
        """Add a frame the recogniser has already answered (a batch recognised at once, then fused in order)."""
        if frame.reason in NO_EVIDENCE:
            self.skipped += 1
            return frame
        posterior = self._fused.update(frame.logits)
        self.bin = frame.bin
        if self.frames == self.fit.gate.frames:
            self._novel = self.fit.gate.is_novel(self._fused.novelty, self.bin)
        if self._decision is None and posterior.max() >= self.fit.threshold:
            self._decision = (int(posterior.argmax()), self.frames)
        return frame

    @property
    def frames(self) -> int:
        """Frames fused so far (``skipped`` ones aside)."""
        return self._fused.frames

    @property
    def posterior(self) -> np.ndarray:
        """The fused posterior [C] over the known classes (uniform before the first fused frame)."""
        if self.frames == 0:
            return np.full(len(self._recognizer.class_names), 1.0 / len(self._recognizer.class_names))
        return self._fused.posterior

    @property
    def decided(self) -> bool:
        """Whether the fused posterior has reached the fitted threshold."""
        return self._decision is not None

    @property
    def decided_at(self) -> int | None:
        """The frame count at which the track was decided (None: not yet)."""
        return None if self._decision is None else self._decision[1]

    @property
    def novel(self) -> bool | None:
        """The track gate's verdict, taken when the track reaches the gate's frame count (as it was fitted and as the
        evaluation scores it) and held from then on: True for an object the run does not know; None before."""
        return self._novel

    @property
    def name(self) -> str | None:
        """The decided identity; None while undecided or when the track gate calls the object unknown."""
        if self._decision is None or self.novel:
            return None
        return self._recognizer.class_names[self._decision[0]]
