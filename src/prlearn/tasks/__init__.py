"""The composition roots: one function per script, from the composed Hydra config to typed objects to work.

Each ``run_<task>(cfg)`` takes the composed config as a plain dict (``prlearn.cli.plain``),
builds the typed objects once (``prlearn.config``) and calls the library; nothing below
these functions reads the config tree. ``scripts/<task>.py`` is a ``@hydra.main`` shim over
one of them, and tests call them directly.
"""

from hydra.core.config_store import ConfigStore


def register_defaults(task: str, node: dict) -> None:
    """Store ``node`` (config keys -> dataclass defaults, :func:`prlearn.schema.defaults_of`) as the Hydra
    config ``<task>_defaults``, which ``conf/<task>.yaml`` lists first: its settings' defaults are then
    written once, in their dataclasses."""
    ConfigStore.instance().store(name=f"{task}_defaults", node=node)
