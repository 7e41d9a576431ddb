"""The barrier population of German work zones (after RSA 21) and how a layout draws from it.

Kinds (all labelled ``barrier``; shapes in the object frame, x along the length):
- ``board``: an Absperrschranke, one striped board on two posts with feet;
- ``double_board``: the same with a second, lower rail;
- ``wall``: a transportable guide-wall element, water-filled plastic (red or white) or concrete;
- ``fence``: a mobile fence panel (Bauzaun) with a striped screen, on two feet.
A row or a transverse group uses one kind, as crews set them; the mix gives the share of groups.
"""
from __future__ import annotations

import numpy as np

from rzdg.sim import materials as mat

KINDS = ('board', 'double_board', 'wall', 'fence')
DEFAULT_MIX = 'board:0.25,double_board:0.15,wall:0.35,fence:0.25'
GAP_M = 0.1                              # between elements set end to end

_WATER_RED = mat.Appearance(mat.SOLID, mat.RED, mat.RED, 0.45, 0.45)
_WATER_WHITE = mat.Appearance(mat.SOLID, mat.WHITE, mat.WHITE, 0.75, 0.75)
_CONCRETE = mat.Appearance(mat.SOLID, (168, 168, 160), (168, 168, 160), 0.3, 0.3)
_FENCE_SCREEN = mat.Appearance(mat.DIAGONAL_DOWN, mat.RED, mat.WHITE, 0.5, 0.9, 0.5)
_FENCE_FOOT = mat.Appearance(mat.SOLID, (40, 40, 42), (40, 40, 42), 0.08, 0.08)


def parse_mix(text: str) -> dict[str, float]:
    """'board:0.3,wall:0.7' -> normalised weights per kind; a clear error for anything else."""
    weights = dict.fromkeys(KINDS, 0.0)
    for item in filter(None, (t.strip() for t in str(text).split(','))):
        kind, sep, value = item.partition(':')
        if not sep or kind.strip() not in KINDS:
            raise ValueError(f'barrier mix item {item!r}: expected <kind>:<weight> with kind in '
                             f'{KINDS}')
        try:
            weight = float(value)
        except ValueError:
            raise ValueError(f'barrier mix item {item!r}: weight is not a number') from None
        if not weight >= 0:
            raise ValueError(f'barrier mix item {item!r}: weight must be >= 0')
        weights[kind.strip()] = weight
    total = sum(weights.values())
    if total <= 0:
        raise ValueError(f'barrier mix {text!r} has no positive weight')
    return {k: w / total for k, w in weights.items()}


def board_shape(rng, rails: int = 1):
    """Absperrschranke 1.6 m long on two posts with feet, 1 m tall, 0.3 m deep."""
    parts = [((0, 0, 0.875), (1.6, 0.04, 0.25), mat.BARRIER_BOARD)]
    if rails == 2:
        parts.append(((0, 0, 0.45), (1.6, 0.04, 0.2), mat.BARRIER_BOARD))
    for sx in (-0.7, 0.7):
        parts.append(((sx, 0, 0.425), (0.05, 0.05, 0.65), mat.BARRIER_STAND))
        parts.append(((sx, 0, 0.05), (0.12, 0.30, 0.10), mat.BARRIER_STAND))
    return parts


def wall_shape(rng):
    """Guide-wall element: water-filled plastic (1.8 m, 1.0 m tall) or concrete (2.0 m, 0.8 m)."""
    if rng.random() < 0.6:
        skin = _WATER_RED if rng.random() < 0.5 else _WATER_WHITE
        return [((0, 0, 0.125), (1.8, 0.5, 0.25), skin), ((0, 0, 0.475), (1.8, 0.4, 0.45), skin),
                ((0, 0, 0.85), (1.8, 0.25, 0.3), skin)]
    return [((0, 0, 0.1), (2.0, 0.6, 0.2), _CONCRETE), ((0, 0, 0.5), (2.0, 0.3, 0.6), _CONCRETE)]


def fence_shape(rng):
    """Mobile fence panel (Bauzaun) 3.45 m long, 2 m tall, with a striped screen, on two feet."""
    parts = [((0, 0, 1.05), (3.35, 0.02, 1.7), _FENCE_SCREEN),
             ((0, 0, 1.96), (3.45, 0.04, 0.04), mat.POLE), ((0, 0, 0.16), (3.45, 0.04, 0.04), mat.POLE)]
    for sx in (-1.7, 1.7):
        parts.append(((sx, 0, 1.0), (0.04, 0.04, 2.0), mat.POLE))
        parts.append(((sx * 0.95, 0, 0.075), (0.22, 0.65, 0.15), _FENCE_FOOT))
    return parts


SHAPES = {'board': lambda rng: board_shape(rng, 1), 'double_board': lambda rng: board_shape(rng, 2),
          'wall': wall_shape, 'fence': fence_shape}
LENGTH_M = {'board': 1.6, 'double_board': 1.6, 'wall': 2.0, 'fence': 3.45}   # longest variant


def pitch_m(kind: str) -> float:
    """Distance between the centres of elements of ``kind`` set end to end."""
    return LENGTH_M[kind] + GAP_M


class BarrierStyle:
    """Draws the kind of each barrier group from the mix and turns elements of longitudinal
    rows across the lane with probability ``across_share``."""

    def __init__(self, mix: str = DEFAULT_MIX, across_share: float = 0.0):
        if not 0.0 <= across_share <= 1.0:
            raise ValueError(f'barrier across share must be in [0, 1], got {across_share}')
        weights = parse_mix(mix)
        self.kinds = [k for k in KINDS if weights[k] > 0]
        self.weights = np.array([weights[k] for k in self.kinds])
        self.across_share = float(across_share)

    def kind(self, rng) -> str:
        return str(self.kinds[int(rng.choice(len(self.kinds), p=self.weights))])

    def turned(self, rng) -> bool:
        return self.across_share > 0 and rng.random() < self.across_share
