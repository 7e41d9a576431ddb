"""Track life cycle: when a track is confirmed and when it dies (AB3DMOT's birth / death).

A track is born from every unmatched detection, confirmed once it has been matched
``min_hits`` times (with ``early_output``, any track seen within the sequence's first
``min_hits`` steps, as AB3DMOT outputs during its warm-up), and dies after ``max_age``
consecutive steps without a match. :class:`LifeCycle` holds one class's rules and applies
them; :class:`LifeCycles` applies every class's at once, by class index, for the tracker's
vectorised step."""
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

    def confirms(self, hits, step: int) -> np.ndarray:
        """Which matched tracks with ``hits`` matches are confirmed at ``step`` (0-based)."""
        return _confirms(hits, self.min_hits, step, self.early_output)

    def dies(self, misses) -> np.ndarray:
        """Which tracks with ``misses`` consecutive unmatched steps die."""
        return np.asarray(misses) >= self.max_age


class LifeCycles:
    """The life cycles of the classes a tracker has seen, in order of first sight, applied
    to tracks by class index (one shared ``early_output``)."""

    def __init__(self, early_output: bool = False):
        self.early_output = bool(early_output)
        self.min_hits = np.zeros(0, dtype=np.int64)
        self.max_age = np.zeros(0, dtype=np.int64)

    def add(self, min_hits: int, max_age: int) -> LifeCycle:
        """Validate and append a class's rules (its index is the number added before)."""
        life = LifeCycle(int(min_hits), int(max_age), self.early_output)
        self.min_hits = np.append(self.min_hits, life.min_hits)
        self.max_age = np.append(self.max_age, life.max_age)
        return life

    def confirms(self, cls_idx, hits, step: int) -> np.ndarray:
        """Which tracks (of classes ``cls_idx``, with ``hits`` matches) are confirmed now."""
        return _confirms(hits, self.min_hits[cls_idx], step, self.early_output)

    def dies(self, cls_idx, misses) -> np.ndarray:
        """Which tracks (of classes ``cls_idx``, ``misses`` unmatched steps in a row) die."""
        return np.asarray(misses) >= self.max_age[cls_idx]


def _confirms(hits, min_hits, step: int, early_output: bool) -> np.ndarray:
    ok = np.asarray(hits) >= min_hits
    if early_output:
        ok |= step < np.asarray(min_hits)
    return ok
