"""A scene's GNSS/INS headings corrected before use: a constant bias removed (read from the
course over ground), then smoothed over time.

Bias: an INS heading can be off by a slowly drifting degree or so (alignment), which moves an
object 50 m away by ~0.9 m, while GNSS positions stay accurate to decimetres. The direction of
a chord of the drive at least ``course_baseline_m`` long (the course over ground) is compared to
the mean INS heading along it; the median difference is the bias (as the rig's GNSS/INS
reference moves along its heading: no side slip). The course errs by the GNSS bias's drift rate
over the speed (0.013 m/s of a 0.3 m, 100 s Gauss-Markov bias at 10 m/s: 0.07 deg). A standing
ego has no course: no correction.

Smoothing:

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

from dataclasses import dataclass, fields

import numpy as np
from filterpy.kalman import KalmanFilter

from rzdg.structures.frames import ENUFrame, Pose, wrap_angle_rad


@dataclass(frozen=True)
class HeadingParams:
    """The geo config's ``headings``: ``smooth_q`` (0: raw), ``course_bias`` (remove the
    constant bias against the course over ground) over chords of ``course_baseline_m``."""

    smooth_q: float = 0.0
    course_bias: bool = False
    course_baseline_m: float = 5.0

    @classmethod
    def from_dict(cls, section) -> 'HeadingParams':
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(section or {}) - known)
        if unknown:
            raise ValueError(f'headings: unknown keys {unknown}, expected some of {sorted(known)}')
        params = cls(**dict(section or {}))
        if params.smooth_q < 0 or params.course_baseline_m <= 0:
            raise ValueError(f'headings: smooth_q must be >= 0 and course_baseline_m > 0, got '
                             f'{params}')
        return params

    @property
    def uses_sequence(self) -> bool:
        """Whether the correction reads every frame of the sequence, not the key frames only."""
        return self.smooth_q > 0 or self.course_bias


def course_heading_bias_deg(poses: list[Pose], baseline_m: float = 5.0,
                            min_chords: int = 3) -> float | None:
    """Median of (mean INS heading along a chord - the chord's course over ground), degrees,
    over the chords from each pose to the first one ``baseline_m`` away; ``None`` when fewer
    than ``min_chords`` such chords exist (a standing or barely moving ego)."""
    if len(poses) < 2:
        return None
    frame = ENUFrame.at_pose(poses[0])
    enu = frame.from_wgs84(np.array([p.lat_deg for p in poses]),
                           np.array([p.lon_deg for p in poses]),
                           np.array([p.alt_m for p in poses]))[:, :2]
    heading = np.unwrap(np.radians([p.yaw_deg for p in poses]))
    travelled = np.r_[0.0, np.cumsum(np.hypot(*np.diff(enu, axis=0).T))]
    ends = np.searchsorted(travelled, travelled + baseline_m)
    diffs = []
    for start, end in enumerate(ends):
        if end >= len(poses):
            break
        east, north = enu[end] - enu[start]
        if np.hypot(east, north) < 0.5 * baseline_m:       # a turn on the spot: no course
            continue
        course = np.arctan2(east, north)                    # compass: from North, clockwise
        diffs.append(wrap_angle_rad(heading[start:end + 1].mean() - course))
    if len(diffs) < min_chords:
        return None
    return float(np.degrees(np.median(diffs)))


def remove_heading_bias(poses: list[Pose], bias_deg: float) -> list[Pose]:
    """Poses with ``bias_deg`` taken off their headings."""
    return [Pose(p.lat_deg, p.lon_deg, p.alt_m, p.roll_deg, p.pitch_deg,
                 float((p.yaw_deg - bias_deg) % 360.0)) for p in poses]


def correct_headings(poses: list[Pose], times_s, params: HeadingParams) -> list[Pose]:
    """A sequence's poses with the heading bias removed (``params.course_bias``) and the
    headings smoothed (``params.smooth_q``), as the module doc says."""
    poses = list(poses)
    if params.course_bias:
        bias = course_heading_bias_deg(poses, params.course_baseline_m)
        if bias is not None:
            poses = remove_heading_bias(poses, bias)
    return smooth_poses(poses, times_s, params.smooth_q)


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
