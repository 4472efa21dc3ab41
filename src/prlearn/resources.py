"""What a job has used so far, for its reports: the process's peak resident memory."""

from __future__ import annotations

import resource


def peak_rss_mib() -> float:
    """Peak resident set size of this process since it started, in MiB (Linux reports ``ru_maxrss`` in KiB)."""
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
