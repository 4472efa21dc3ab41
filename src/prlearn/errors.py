"""The one exception type for user mistakes (bad config, bad file, bad mesh).

Scripts catch :class:`PrlearnError`, print ``error: <message>`` and exit with status 2,
without a traceback. Bugs raise ordinary exceptions.
"""


class PrlearnError(Exception):
    """A user mistake, with a one-line message naming the offending field or path."""


def require(condition: bool, message: str) -> None:
    """Raise :class:`PrlearnError` with ``message`` unless ``condition`` holds."""
    if not condition:
        raise PrlearnError(message)
