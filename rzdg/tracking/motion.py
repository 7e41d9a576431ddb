"""The constant-velocity 3D motion model of a track (AB3DMOT's): its state layout and noise
parameters. :class:`rzdg.tracking.batch_kf.BatchedCVKF` runs it for every track at once; its
one-track filterpy reference lives with the tests (``tests/reference_kf.py``), which check the
two agree.

Boxes are ``(x, y, z_bottom, l, w, h, yaw)`` in a z-up metric frame (LiDAR or ENU, see
:mod:`rzdg.tracking.tracker`); yaw in radians around z.  The state appends the centre velocity:
``[x, y, z, l, w, h, yaw, vx, vy, vz]``.  Velocities are per tracker step unless the caller
passes ``dt`` in seconds.
"""
from __future__ import annotations

from dataclasses import dataclass

DIM_X, DIM_Z = 10, 7
YAW = 6


@dataclass(frozen=True)
class KFParams:
    """Noise of the filter (standard deviations; metres, radians, per step).

    AB3DMOT's values: P0 = 10 I (velocities 1e4), Q = I (velocities 0.01), R = I.
    ``meas_std_per_m`` grows the position measurement noise with the detection's range,
    so near detections (better boxes, less heading-error leverage) weigh more.
    """

    init_std: float = 10 ** 0.5
    init_vel_std: float = 100.0
    process_std: float = 1.0
    process_vel_std: float = 0.1
    meas_std: float = 1.0
    meas_std_per_m: float = 0.0
    meas_yaw_std_rad: float = 1.0

    @classmethod
    def from_dict(cls, cfg: dict | None) -> 'KFParams':
        cfg = dict(cfg or {})
        unknown = set(cfg) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f'unknown Kalman filter parameters {sorted(unknown)}; expected '
                             f'{sorted(cls.__dataclass_fields__)}')
        return cls(**{k: float(v) for k, v in cfg.items()})
