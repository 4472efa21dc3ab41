"""prlearn: learning and classical methods for partially resolved space objects.

Layers (lower layers never import higher ones)::

    errors, geometry  ->  catalog  ->  render  ->  (data, models, ...)  ->  scripts

See ``docs/architecture.md`` for the frames and conventions used throughout.
"""

from prlearn.errors import PrlearnError

__all__ = ["PrlearnError"]
__version__ = "0.1.0"
