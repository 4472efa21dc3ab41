"""Which process of a data-parallel job this is, from the launcher's environment, before any process group.

Lightning reads the rank at import from ``RANK``, ``LOCAL_RANK``, ``SLURM_PROCID`` or
``JSM_NAMESPACE_RANK`` (whichever its launcher, torchrun or SLURM sets), so a rank other
than zero is known as soon as its process starts: under SLURM every rank starts the whole
script at once; under Lightning's own launcher rank 1.. start when rank 0 first calls ``fit``.
Rank 0 alone renders datasets, writes the run's files and reports; the other ranks train.
"""

from __future__ import annotations

import contextlib
import logging
import os
import warnings
from collections.abc import Iterator

from lightning.pytorch.utilities import rank_zero_only


def is_rank_zero() -> bool:
    """Whether this process is rank 0 of its job (also true outside data-parallel jobs)."""
    return rank_zero_only.rank == 0


def ranks_start_together() -> bool:
    """Whether every rank started the script at once (SLURM tasks), rather than rank 0 first (Lightning's launcher)."""
    return int(os.environ.get("SLURM_NTASKS", "1")) > 1


#: The loggers Lightning reports through (``rank_zero_info`` and its launchers).
LIGHTNING_LOGGERS = ("lightning", "lightning.pytorch", "lightning.fabric")


@contextlib.contextmanager
def quiet_lightning() -> Iterator[None]:
    """Lightning's info lines off for a block (a Trainer built only to check its config says nothing)."""
    loggers = [logging.getLogger(name) for name in LIGHTNING_LOGGERS]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.WARNING)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def quiet_other_ranks() -> None:
    """On a rank other than zero, print warnings and errors only (one line per event, not one per rank)."""
    if is_rank_zero():
        return
    logging.getLogger().setLevel(logging.WARNING)
    for name in (*LIGHTNING_LOGGERS, "prlearn"):
        logging.getLogger(name).setLevel(logging.WARNING)
    warnings.simplefilter("ignore")
