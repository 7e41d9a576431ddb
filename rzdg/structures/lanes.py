"""Lanes of a carriageway and which of them a roadwork zone takes, one rule for the simulator's
truth and for the inference from geo-localized devices.

Lateral offsets ``d`` are metres from the road's centre line, positive to the left (as
:mod:`rzdg.sim.road`); the ``n`` lanes in the direction of travel lie at ``d < 0`` (right-hand
traffic), lane 0 next to the centre line, so lane ``k`` is WZDx lane order ``k + 1`` (order 1 is
the left-most). A zone *covers* a lane when the lateral span of its devices contains the lane's
centre line: that lane is closed. Inferred from detected devices, the span is per group of
devices across the road (:func:`lateral_spans`), so that a false device far across the road
does not stretch it. When a zone covers every lane of the direction, traffic still
passes (the survey vehicle did): the lanes shift away from the work area.
"""
from __future__ import annotations

import numpy as np

STATUSES = ('open', 'closed', 'shift-left', 'shift-right')


def lane_centres_m(num_lanes: int, lane_width_m: float) -> np.ndarray:
    """``d`` of each lane's centre line, lane 0 (left-most) first."""
    return -(np.arange(num_lanes) + 0.5) * lane_width_m


def lateral_spans(offsets_m, gap_m: float = np.inf) -> list[tuple[float, float]]:
    """``(d_lo, d_hi)`` of each group of devices across the road: sorted by offset, a group
    ends where the next device is more than ``gap_m`` away (inf: one span of them all)."""
    d = np.sort(np.asarray(offsets_m, dtype=np.float64).reshape(-1))
    if not len(d):
        return []
    cuts = np.flatnonzero(np.diff(d) > gap_m) + 1
    return [(float(g[0]), float(g[-1])) for g in np.split(d, cuts)]


def lane_statuses(num_lanes: int, lane_width_m: float, span_m) -> list[str]:
    """Each lane's status (:data:`STATUSES`) under a work area spanning ``span_m = (d_lo,
    d_hi)`` across the road."""
    return spans_lane_statuses(num_lanes, lane_width_m, [(min(span_m), max(span_m))])


def spans_lane_statuses(num_lanes: int, lane_width_m: float, spans) -> list[str]:
    """Each lane's status under work areas spanning ``spans`` (``[(d_lo, d_hi), ...]``): a lane
    is covered when its centre line lies within one of them."""
    centres = lane_centres_m(num_lanes, lane_width_m)
    covering = [(float(lo), float(hi)) for lo, hi in spans
                if np.any((centres >= lo) & (centres <= hi))]
    covered = np.zeros(num_lanes, bool)
    for lo, hi in covering:
        covered |= (centres >= lo) & (centres <= hi)
    if num_lanes and covered.all():
        # the work is on the side of the covering spans' middle away from the lanes' middle
        lo, hi = min(c[0] for c in covering), max(c[1] for c in covering)
        away = 'shift-left' if (lo + hi) / 2 < centres.mean() else 'shift-right'
        return [away] * num_lanes
    return ['closed' if c else 'open' for c in covered]


def vehicle_impact(statuses) -> str:
    """WZDx ``vehicle_impact`` of a direction's lane statuses (left-most first)."""
    statuses = list(statuses)
    if not statuses:
        return 'unknown'
    if all(s == 'shift-left' for s in statuses):
        return 'all-lanes-open-shift-left'
    if all(s == 'shift-right' for s in statuses):
        return 'all-lanes-open-shift-right'
    closed = [k for k, s in enumerate(statuses) if s == 'closed']
    if not closed:
        return 'all-lanes-open'
    if len(closed) == len(statuses):
        return 'all-lanes-closed'
    if closed == list(range(len(statuses) - len(closed), len(statuses))):
        return 'some-lanes-closed-merge-left'      # the right-most lanes are closed
    if closed == list(range(len(closed))):
        return 'some-lanes-closed-merge-right'     # the left-most lanes are closed
    return 'some-lanes-closed'
