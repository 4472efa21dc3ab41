"""A Lightning callback the DDP tests add through the command line (``+callbacks.recorder=...``): each rank
appends one line per training batch, ``<epoch> <sha1 of the batch's images>``, to ``<folder>/rank<r>.txt``."""

from __future__ import annotations

import hashlib
from pathlib import Path

import lightning as L


class BatchRecorder(L.Callback):
    def __init__(self, folder: str):
        self.folder = Path(folder)

    def on_train_batch_start(self, trainer, module, batch, batch_idx):
        images = batch[0].detach().cpu().contiguous().numpy()
        self.folder.mkdir(parents=True, exist_ok=True)
        with open(self.folder / f"rank{trainer.global_rank}.txt", "a") as f:
            f.write(f"{trainer.current_epoch} {hashlib.sha1(images.tobytes()).hexdigest()}\n")
