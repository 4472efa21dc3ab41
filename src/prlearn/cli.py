"""What every script shares: user errors become ``error: ...`` on stderr and exit status 2."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable

from omegaconf import DictConfig, OmegaConf

from prlearn.errors import PrlearnError


def plain(cfg: DictConfig) -> dict:
    """The composed config as plain, resolved Python values."""
    return OmegaConf.to_container(cfg, resolve=True)


def user_errors_exit(fn: Callable) -> Callable:
    """Decorate a script's main: a PrlearnError prints one line and exits 2, without a traceback."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except PrlearnError as exc:
            print(f"error: {exc}", file=sys.stderr)
            sys.exit(2)

    return wrapper
