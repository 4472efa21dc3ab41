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


def first_line(exc: BaseException, limit: int = 200) -> str:
    """The first line of an exception's message (its type's name when the message is empty), at most ``limit``
    characters: what a one-line error quotes of a library's exception."""
    lines = str(exc).strip().splitlines()
    return (lines[0] if lines else type(exc).__name__)[:limit]
