"""Draws of the detector-error model (rzdg.sim.detector_model): values from a measured
histogram, a range bin's statistics with the class's as fallback, a TP box's errors."""
from __future__ import annotations

import numpy as np

from rzdg.structures.frames import wrap_angle_rad

MIN_BIN_SAMPLES = 5              # a range bin with fewer TPs / scores falls back on the class's
HALF_NORMAL_MEDIAN = 0.6745      # median of |N(0, 1)|
ASE_PER_SIZE_STD = 3 * np.sqrt(2 / np.pi)   # mean ASE ~ sum over 3 axes of E|e|, e ~ N(0, s)


def draw_from_histogram(edges, counts, quantiles) -> np.ndarray:
    """Values at ``quantiles`` (in [0, 1)) of a histogram, uniform within its bins."""
    counts = np.asarray(counts, dtype=np.float64)
    quantiles = np.asarray(quantiles, dtype=np.float64)
    if counts.sum() <= 0:
        return edges[0] + quantiles * (edges[-1] - edges[0])
    cdf = np.concatenate([[0.0], np.cumsum(counts) / counts.sum()])
    k = np.clip(np.searchsorted(cdf, quantiles, side='right') - 1, 0, len(counts) - 1)
    within = (quantiles - cdf[k]) / np.maximum(cdf[k + 1] - cdf[k], 1e-12)
    return edges[k] + np.clip(within, 0.0, 1.0) * (edges[k + 1] - edges[k])


def scores_of(table: dict, label: str) -> np.ndarray:
    counts = table.get(label)
    return counts if counts is not None and counts.sum() >= MIN_BIN_SAMPLES else table['']


def error_stats(errors: dict, label: str) -> dict:
    stats = errors['by_range_m'].get(label)
    return stats if stats is not None and stats['n'] >= MIN_BIN_SAMPLES else errors


def box_errors(lidar_box, stats: dict, rng: np.random.Generator) -> np.ndarray:
    """A LiDAR box ``x y z l w h yaw`` with the TP errors of ``stats`` (a ``tp_errors`` entry):
    centre offsets along / across the box, yaw and relative size."""
    box = np.array(lidar_box, dtype=np.float64)
    if not stats['n']:
        return box
    lon_m = rng.normal(stats['longitudinal_m']['mean'], stats['longitudinal_m']['std'])
    lat_m = rng.normal(stats['lateral_m']['mean'], stats['lateral_m']['std'])
    cos, sin = np.cos(box[6]), np.sin(box[6])
    box[0] += lon_m * cos - lat_m * sin
    box[1] += lon_m * sin + lat_m * cos
    box[6] = wrap_angle_rad(box[6] + rng.normal() * stats['aoe_rad']['median'] / HALF_NORMAL_MEDIAN)
    box[3:6] *= np.clip(1.0 + rng.normal(size=3) * stats['ase']['mean'] / ASE_PER_SIZE_STD, 0.2,
                        None)
    return box
