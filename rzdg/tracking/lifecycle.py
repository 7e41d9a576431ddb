"""Track life cycle (AB3DMOT rules): birth, confirmation after ``min_hits``, death after
``max_age`` steps without a match.

A track is born from every unmatched detection.  It is *confirmed* once it has ``min_hits``
matched detections (or, with ``early_output``, when it is seen within the sequence's first
``min_hits`` steps, AB3DMOT's start-up rule).  It dies once ``max_age`` consecutive steps went by
without a match (``max_age=1``: the first miss ends it).  Only confirmed tracks become tracklets.
:class:`~rzdg.tracking.tracker.RZDGTracker` applies the rules to all its tracks at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LifeCycle:
    """Birth / confirmation / death rules of one class."""

    min_hits: int = 1
    max_age: int = 1
    early_output: bool = False

    def __post_init__(self):
        if self.min_hits < 1 or self.max_age < 1:
            raise ValueError(f'min_hits and max_age must be >= 1, got {self.min_hits}, '
                             f'{self.max_age}')


def confirms(hits, min_hits, step: int, early_output: bool) -> np.ndarray:
    """Which matched tracks are confirmed at ``step`` (0-based): ``min_hits`` matches, or with
    ``early_output`` any track seen within the sequence's first ``min_hits`` steps."""
    ok = np.asarray(hits) >= min_hits
    if early_output:
        ok |= step < np.asarray(min_hits)
    return ok


def dies(misses, max_age) -> np.ndarray:
    """Which tracks die: ``max_age`` consecutive steps without a match."""
    return np.asarray(misses) >= max_age
