"""A trained run's recogniser from its checkpoints, with torch alone (no Lightning, Mitsuba or matplotlib).

A bin's ``best.ckpt`` (``prlearn.learn.run``) is a Lightning checkpoint: a dict whose
``hyper_parameters`` hold the network's :class:`ModelConfig` and class names and whose
``state_dict`` holds the LightningModule's weights, the network's under ``net.``. It is read
with ``torch.load(weights_only=True)`` (:func:`read_checkpoint`), so loading runs no pickled code: a run
folder is data, never code. Every reader of a run's checkpoints (evaluation, export, fine-tuning, warm start,
resume) goes through it.
"""

from __future__ import annotations

from pathlib import Path

import torch

from prlearn.errors import PrlearnError, first_line, require
from prlearn.geometry.phase import bins_from_config
from prlearn.learn.calibration import bin_temperature
from prlearn.learn.ensemble import MemberMean
from prlearn.learn.model import FiveConvNet, ModelConfig
from prlearn.learn.recognizer import PhaseBinnedRecognizer
from prlearn.learn.run import checkpoint_path, load_run_config, trained_bins

#: The LightningModule attribute that holds the network (``RecognizerModule.net``).
NETWORK_PREFIX = "net."


def read_checkpoint(path: Path) -> dict:
    """A checkpoint file as a dict of tensors and plain values, unpickled with ``weights_only=True`` (only
    tensors, containers and primitive types are built; a pickled object of any other type is refused, not run).
    A one-line error names the file when it is missing, damaged, or holds anything else."""
    path = Path(path)
    require(path.is_file(), f"{path}: checkpoint missing")
    try:
        checkpoint = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 (a damaged or crafted file fails in many ways)
        raise PrlearnError(f"{path}: not a checkpoint of a prlearn bin network ({first_line(exc)})") from None
    require(isinstance(checkpoint, dict), f"{path}: not a checkpoint (a {type(checkpoint).__name__}, not a dict)")
    return checkpoint


def load_bin_network(path: Path, expected: ModelConfig, bin_index: int | None = None) -> tuple[FiveConvNet, tuple[str, ...]]:
    """The network of one checkpoint (eval mode) and its class names, checked against ``expected`` (and, when
    given, against the phase bin whose slot it fills: another bin's network would answer for the wrong phases)."""
    path = Path(path)
    require(path.is_file(), f"{path}: checkpoint missing; train this bin first")
    checkpoint = read_checkpoint(path)
    try:
        hparams, state = checkpoint["hyper_parameters"], checkpoint["state_dict"]
        stored = ModelConfig.from_dict(hparams["model"])
        trained_bin = hparams.get("bin_index")
    except Exception as exc:  # noqa: BLE001 (a foreign file fails in many ways)
        raise PrlearnError(f"{path}: not a checkpoint of a prlearn bin network ({first_line(exc)})") from None
    require(stored == expected, f"{path}: trained with model config {stored.as_dict()}, but the run config "
            f"says {expected.as_dict()}; evaluate it with the run it came from")
    require(bin_index is None or trained_bin == bin_index,
            f"{path}: a network of bin {trained_bin} in the slot of bin {bin_index}; copy each bin's own checkpoint")
    net = FiveConvNet(stored).to(memory_format=torch.channels_last)  # as trained (RecognizerModule)
    net.load_state_dict({k[len(NETWORK_PREFIX):]: v for k, v in state.items() if k.startswith(NETWORK_PREFIX)})
    return net.eval(), tuple(hparams["class_names"])


def _calibrated_networks(run_dir: Path, bins: tuple, expected: ModelConfig) -> tuple[list[FiveConvNet], tuple[str, ...]]:
    """A run's bin networks, each with its temperature, and their class names."""
    trained_bins(run_dir, len(bins))
    loaded = [load_bin_network(checkpoint_path(run_dir, k), expected, k) for k in range(len(bins))]
    names = loaded[0][1]
    require(all(n == names for _, n in loaded), f"{run_dir}: the bin networks were trained on different object lists")
    for k, (net, _) in enumerate(loaded):
        net.temperature.fill_(bin_temperature(run_dir, k))
    return [net for net, _ in loaded], names


def _member_networks(member: Path, bins: tuple, expected: ModelConfig, names: tuple[str, ...]) -> list[FiveConvNet]:
    """An ensemble member's calibrated bin networks, checked against the first run's bins, model and objects."""
    cfg = load_run_config(member)
    require(bins_from_config(cfg["bins"]) == bins, f"members: {member} was trained on other phase bins than the "
            "first run; an ensemble's members answer for the same bins")
    require(ModelConfig.from_dict(cfg["model"]) == expected, f"members: {member} has another model config than the "
            "first run; an ensemble's members share one architecture and input normalisation")
    networks, member_names = _calibrated_networks(member, bins, expected)
    require(member_names == names, f"members: {member} was trained on {list(member_names)}, the first run on "
            f"{list(names)}; an ensemble's members know the same objects in the same order")
    return networks


def load_recognizer(run_dir: str | Path, routing: str | None = None,
                    members: tuple[str | Path, ...] = ()) -> PhaseBinnedRecognizer:
    """The run's bin networks behind the phase router, calibrated, in eval mode.

    ``routing`` (``prlearn.learn.recognizer``): None takes the run config's (``blend`` if it names none).
    ``members``: other runs of the same bins, model config and objects (e.g. trained with another ``seed``);
    each bin's network is then the deep ensemble of the runs' networks of that bin (``prlearn.learn.ensemble``).
    """
    run_dir = Path(run_dir)
    cfg = load_run_config(run_dir)
    bins = bins_from_config(cfg["bins"])
    expected = ModelConfig.from_dict(cfg["model"])
    networks, names = _calibrated_networks(run_dir, bins, expected)
    if members:
        others = [_member_networks(Path(m), bins, expected, names) for m in members]
        networks = [MemberMean([net, *(o[k] for o in others)]) for k, net in enumerate(networks)]
    return PhaseBinnedRecognizer(networks, bins, names, routing or cfg.get("routing", "blend")).eval()
