"""Track life cycle (AB3DMOT rules): birth, confirmation after ``min_hits``, death after
``max_age`` steps without a match.

A track is born from every unmatched detection.  It is *confirmed* once it has ``min_hits``
matched detections (or, with ``early_output``, when it is seen within the sequence's first
``min_hits`` steps, AB3DMOT's start-up rule).  It dies once ``max_age`` consecutive steps went by
without a match (``max_age=1``: the first miss ends it).  Only confirmed tracks become tracklets.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Track:
    """A track and its history: ``observations`` are (step, detection index) pairs; its
    Kalman state is a row of its class tracker's batched filter."""

    track_id: int
    cls: str
    born_step: int
    hits: int = 1
    misses: int = 0
    confirmed: bool = False
    observations: list = field(default_factory=list)
    scores: list = field(default_factory=list)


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

    def birth(self, track: Track, step: int, det_idx: int, score: float) -> Track:
        track.observations.append((step, det_idx))
        track.scores.append(score)
        self._maybe_confirm(track, step)
        return track

    def hit(self, track: Track, step: int, det_idx: int, score: float):
        track.hits += 1
        track.misses = 0
        track.observations.append((step, det_idx))
        track.scores.append(score)
        self._maybe_confirm(track, step)

    def miss(self, track: Track):
        track.misses += 1

    def is_dead(self, track: Track) -> bool:
        return track.misses >= self.max_age

    def _maybe_confirm(self, track: Track, step: int):
        if track.hits >= self.min_hits or (self.early_output and step < self.min_hits):
            track.confirmed = True
