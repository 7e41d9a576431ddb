"""Smoothing of a scene's GNSS/INS headings over time.

A heading error of 2 degrees (the paper's simulator) moves an object 50 m away by 1.7 m, more
than the 1 m budget, while the true heading of a car changes smoothly.  The headings of every
frame of a scene's sequence go through a constant-yaw-rate Kalman filter and its
Rauch-Tung-Striebel smoother (filterpy), on the unwrapped angle, so no raw heading is averaged.
The measurement noise is estimated from the data (median absolute second difference, which a
smooth drive barely moves): white noise of 2 degrees is smoothed to about 0.5 degree, while
accurate headings (the real data's 0.1 degree) pass almost unchanged.  ``q`` is the spectral
density of the yaw acceleration (rad^2/s^3): larger follows sharper manoeuvres, smooths less.
Positions are kept (centimetre GNSS noise is harmless here).
"""
from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter

from rzdg.structures.frames import Pose


def heading_noise_rad(yaw_unwrapped_rad) -> float:
    """Std of white noise on a smooth angle sequence, from its second differences (robust)."""
    d2 = np.diff(np.asarray(yaw_unwrapped_rad, dtype=np.float64), 2)
    if len(d2) == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0))


def smooth_headings_rad(times_s, yaw_unwrapped_rad, q: float,
                        noise_rad: float | None = None) -> np.ndarray:
    """RTS-smoothed unwrapped headings (rad) of strictly increasing ``times_s``."""
    t = np.asarray(times_s, dtype=np.float64)
    yaw = np.asarray(yaw_unwrapped_rad, dtype=np.float64)
    if len(t) < 3:
        return yaw.copy()
    var = max(heading_noise_rad(yaw) if noise_rad is None else noise_rad, 1e-6) ** 2
    kf = KalmanFilter(dim_x=2, dim_z=1)
    kf.x = np.array([[yaw[0]], [0.0]])
    kf.P = np.diag([var, 1.0])
    kf.H = np.array([[1.0, 0.0]])
    kf.R = np.array([[var]])
    dts = np.diff(t, prepend=t[0] - (t[1] - t[0]))
    fs = [np.array([[1.0, dt], [0.0, 1.0]]) for dt in dts]
    qs = [q * np.array([[dt ** 3 / 3, dt ** 2 / 2], [dt ** 2 / 2, dt]]) for dt in dts]
    means, covs, _, _ = kf.batch_filter(yaw.reshape(-1, 1, 1), Fs=fs, Qs=qs)
    smoothed, _, _, _ = kf.rts_smoother(means, covs, Fs=fs, Qs=qs)
    return smoothed[:, 0, 0]


def smooth_poses(poses: list[Pose], times_s, q: float) -> list[Pose]:
    """Poses with their headings smoothed (see module doc; ``q``: the geo config's
    ``headings.smooth_q``); ``q <= 0`` returns them as is."""
    if q <= 0 or len(poses) < 3:
        return list(poses)
    yaw = np.unwrap(np.radians([p.yaw_deg for p in poses]))
    yaw_deg = np.degrees(smooth_headings_rad(times_s, yaw, q)) % 360.0
    return [Pose(p.lat_deg, p.lon_deg, p.alt_m, p.roll_deg, p.pitch_deg, float(y))
            for p, y in zip(poses, yaw_deg)]
