"""What every script shares: user errors become ``error: ...`` on stderr and exit status 2, and a run that
failed that way leaves no empty Hydra run folder behind."""

from __future__ import annotations

import functools
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import MissingMandatoryValue

from prlearn.errors import PrlearnError


def plain(cfg: DictConfig) -> dict:
    """The composed config as plain, resolved Python values."""
    return OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)


def user_errors_exit(fn: Callable) -> Callable:
    """Decorate a script's main: a PrlearnError prints one line and exits 2, without a traceback."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (PrlearnError, MissingMandatoryValue) as exc:
            message = str(exc) if isinstance(exc, PrlearnError) else f"{exc.full_key}: missing; pass {exc.full_key}=..."
            print(f"error: {message}", file=sys.stderr)
            remove_unused_run_folder()
            sys.exit(2)

    return wrapper


#: What Hydra itself writes into a run folder: nothing of the job's.
HYDRA_OWN = (".hydra",)


def remove_unused_run_folder() -> None:
    """Delete this Hydra run's folder if it holds only Hydra's own files (its config copy and job log), and the
    empty folders above it that Hydra made (up to the working directory)."""
    try:
        from hydra.core.hydra_config import HydraConfig

        folder = Path(HydraConfig.get().runtime.output_dir).resolve()
    except (ImportError, ValueError):
        return
    stop = Path.cwd().resolve()
    if folder == stop or not folder.is_dir() or not folder.is_relative_to(stop):
        return
    if any(e.name not in HYDRA_OWN and e.suffix != ".log" for e in folder.iterdir()):
        return
    shutil.rmtree(folder, ignore_errors=True)
    for parent in folder.parents:
        if parent == stop or not parent.is_relative_to(stop) or any(parent.iterdir()):
            break
        parent.rmdir()
