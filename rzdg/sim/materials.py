"""Surface appearance shared by the camera (RGB) and the LiDAR (reflectivity).

A part's appearance is a texture kind plus two colours / reflectivities; the texture decides per
hit point which of the two applies. Real barriers and road beacons carry red / white
retro-reflective stripes: beacons narrow stripes rising to the right, barrier boards wide stripes
falling to the right, so the two classes look different at the same distance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SOLID, DIAGONAL_UP, DIAGONAL_DOWN, FACADE, FOLIAGE, BAND = range(6)

RED = (200, 20, 25)
WHITE = (235, 235, 230)


@dataclass(frozen=True)
class Appearance:
    kind: int = SOLID
    colour_a: tuple = (128, 128, 128)   # RGB 0..255
    colour_b: tuple = (128, 128, 128)
    refl_a: float = 0.3                 # LiDAR reflectivity 0..1
    refl_b: float = 0.3
    period_m: float = 1.0               # stripe period, window pitch, band offset from the top


BEACON_PANEL = Appearance(DIAGONAL_UP, RED, WHITE, 0.55, 0.95, 0.14)
BARRIER_BOARD = Appearance(DIAGONAL_DOWN, RED, WHITE, 0.55, 0.95, 0.36)
BEACON_FOOT = Appearance(SOLID, (30, 30, 32), (30, 30, 32), 0.08, 0.08)
BARRIER_STAND = Appearance(SOLID, (215, 190, 40), (215, 190, 40), 0.35, 0.35)
POLE = Appearance(SOLID, (150, 150, 155), (150, 150, 155), 0.3, 0.3)
DELINEATOR = Appearance(BAND, (240, 240, 235), (20, 20, 20), 0.8, 0.1, 0.12)
TRUNK = Appearance(SOLID, (90, 65, 45), (90, 65, 45), 0.25, 0.25)
GLASS = Appearance(SOLID, (40, 50, 60), (40, 50, 60), 0.05, 0.05)


def foliage(rng) -> Appearance:
    base = np.array([60, 110, 45]) * rng.uniform(0.7, 1.2)
    return Appearance(FOLIAGE, tuple(np.clip(base, 0, 255)), tuple(np.clip(base * 0.6, 0, 255)),
                      0.35, 0.25, 0.4)


def facade(rng) -> Appearance:
    wall = [(200, 185, 160), (170, 170, 165), (185, 120, 95), (220, 215, 200)][rng.integers(4)]
    return Appearance(FACADE, wall, (60, 75, 90), 0.3, 0.05, float(rng.uniform(2.8, 3.6)))


def car_paint(rng) -> Appearance:
    colours = [(180, 25, 25), (230, 230, 230), (25, 25, 30), (120, 120, 125), (30, 60, 140),
               (200, 200, 205), (140, 20, 20)]
    colour = colours[rng.integers(len(colours))]
    return Appearance(SOLID, colour, colour, 0.4, 0.4)


def sign_face(rng) -> Appearance:
    return Appearance(BAND, (240, 240, 240), RED, 0.9, 0.6, 0.05)


def hash01(seed: int, *coords) -> np.ndarray:
    """Deterministic pseudo-random value in [0, 1) per integer cell (for texture noise)."""
    h = np.full(np.shape(coords[0]), (seed * 0x9E3779B1) & 0xFFFFFFFF, dtype=np.uint32)
    for c in coords:
        h ^= (np.asarray(c, dtype=np.int64) & 0xFFFFFFFF).astype(np.uint32) * np.uint32(0x85EBCA6B)
        h ^= h >> np.uint32(13)
        h *= np.uint32(0xC2B2AE35)
        h ^= h >> np.uint32(16)
    return h.astype(np.float64) / 4294967296.0


def texture_select(app: Appearance, local: np.ndarray, half: np.ndarray,
                   face_axis: np.ndarray) -> np.ndarray:
    """(N,) weight of colour_b (0 or 1, foliage in between) at part-local hit points (N, 3)."""
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    p = app.period_m
    if app.kind == SOLID:
        return np.zeros(len(local))
    if app.kind == DIAGONAL_UP:
        return (np.floor((x + z) / p) % 2).astype(np.float64)
    if app.kind == DIAGONAL_DOWN:
        return (np.floor((x - z) / p) % 2).astype(np.float64)
    if app.kind == BAND:
        depth = half[2] - z
        return ((depth > p) & (depth < p + 0.2)).astype(np.float64)
    if app.kind == FACADE:
        along = np.where(face_axis == 0, y, x)
        fa, fz = (along / p) % 1.0, ((z + half[2]) / p) % 1.0
        window = (fa > 0.3) & (fa < 0.75) & (fz > 0.35) & (fz < 0.8) & (face_axis != 2)
        return window.astype(np.float64)
    if app.kind == FOLIAGE:
        cell = np.floor(local / p).astype(np.int64)
        return hash01(7, cell[:, 0], cell[:, 1], cell[:, 2])
    raise ValueError(f'unknown texture kind {app.kind}')


def appearance_at(app: Appearance, local, half, face_axis):
    """RGB (N, 3) float 0..255 and reflectivity (N,) of a part's hit points."""
    wb = texture_select(app, local, half, face_axis)
    col = (np.asarray(app.colour_a, np.float64)[None] * (1 - wb[:, None])
           + np.asarray(app.colour_b, np.float64)[None] * wb[:, None])
    refl = app.refl_a * (1 - wb) + app.refl_b * wb
    return col, refl
