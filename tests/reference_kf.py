"""The one-track reference of RZDG's Kalman filter: AB3DMOT's constant-velocity model on
filterpy's :class:`KalmanFilter`, which :class:`rzdg.tracking.batch_kf.BatchedCVKF` must equal
(tests/tracking/test_tracking.py, tests/geo/test_geo_paper.py)."""
from __future__ import annotations

import math

import numpy as np
from filterpy.kalman import KalmanFilter

from rzdg.tracking.motion import DIM_X, DIM_Z, YAW, KFParams


def _wrap(angle_rad: float) -> float:
    """Scalar angle to [-pi, pi) (hot path: math, not numpy)."""
    return (angle_rad + math.pi) % (2 * math.pi) - math.pi


_EYE_Z = np.eye(DIM_Z)


def _inv_diagonal(mat: np.ndarray) -> np.ndarray:
    """Inverse of the innovation covariance S = H P H' + R, which is diagonal here: F, Q, R and
    P0 couple each position only with its own velocity, so positions, sizes and yaw never
    correlate with each other."""
    return _EYE_Z / mat.diagonal()


class ConstantVelocityKF:
    """One box's filterpy :class:`KalmanFilter` with AB3DMOT's orientation handling."""

    def __init__(self, box, params: KFParams = KFParams()):
        self.params = params
        kf = KalmanFilter(dim_x=DIM_X, dim_z=DIM_Z)
        kf.F = np.eye(DIM_X)
        kf.F[0, 7] = kf.F[1, 8] = kf.F[2, 9] = 1.0
        kf.H = np.eye(DIM_Z, DIM_X)
        kf.P = np.diag([params.init_std ** 2] * DIM_Z + [params.init_vel_std ** 2] * 3)
        self._q = np.diag([params.process_std ** 2] * DIM_Z + [params.process_vel_std ** 2] * 3)
        kf.Q = self._q.copy()
        kf.x = np.zeros((DIM_X, 1))
        kf.x[:DIM_Z, 0] = np.asarray(box, dtype=np.float64)
        kf.x[YAW, 0] = _wrap(kf.x[YAW, 0])
        kf.inv = _inv_diagonal
        self._r_diag = np.array([params.meas_std] * 6 + [params.meas_yaw_std_rad]) ** 2
        self._r = np.diag(self._r_diag)
        self._r_work = self._r.copy()  # filterpy does not keep the R it is given
        self.kf = kf
        self._dt = 1.0

    def measurement_noise(self, range_m: float = 0.0) -> np.ndarray:
        """7x7 R of a detection at ``range_m`` metres."""
        return self._noise(range_m).copy()

    def _noise(self, range_m: float) -> np.ndarray:
        if not self.params.meas_std_per_m:
            return self._r
        r = self._r_work
        r[0, 0] = r[1, 1] = r[2, 2] = (self.params.meas_std
                                       + self.params.meas_std_per_m * range_m) ** 2
        return r

    def predict(self, dt: float = 1.0):
        if dt != self._dt:
            self.kf.F[0, 7] = self.kf.F[1, 8] = self.kf.F[2, 9] = dt
            self.kf.Q = self._q * dt
            self._dt = dt
        self.kf.predict()
        self.kf.x[YAW, 0] = _wrap(self.kf.x[YAW, 0])

    def move(self, motion):
        """Carry the track into another frame by the 4x4 rigid ``motion`` (ego-motion
        compensation): centre moved, centre and velocity rotated, yaw turned with the box's
        heading; P becomes A P A' with A the state's Jacobian (yaw's taken as 1, exact for a
        turn about the vertical)."""
        motion = np.asarray(motion, dtype=np.float64)
        rot = motion[:3, :3]
        x = self.kf.x[:, 0]
        x[0:3] = rot @ x[0:3] + motion[:3, 3]
        x[DIM_Z:] = rot @ x[DIM_Z:]
        head = rot[:2, :2] @ np.array([math.cos(x[YAW]), math.sin(x[YAW])])
        x[YAW] = _wrap(math.atan2(head[1], head[0]))
        jac = np.eye(DIM_X)
        jac[0:3, 0:3] = jac[DIM_Z:, DIM_Z:] = rot
        self.kf.P = jac @ self.kf.P @ jac.T

    def update(self, box, range_m: float = 0.0):
        z = np.array(box, dtype=np.float64).reshape(DIM_Z, 1)  # a copy: the yaw is edited
        # AB3DMOT orientation correction: a box and its 180-degree flip are the same box,
        # so bring the measured yaw within 90 degrees of the predicted one before updating
        pred_yaw = float(self.kf.x[YAW, 0])
        diff = _wrap(float(z[YAW, 0]) - pred_yaw)
        if abs(diff) > math.pi / 2:
            diff = _wrap(diff + math.pi)
        z[YAW, 0] = pred_yaw + diff
        self.kf.update(z, R=self._noise(range_m))
        self.kf.x[YAW, 0] = _wrap(self.kf.x[YAW, 0])

    @property
    def box(self) -> np.ndarray:
        """Current box estimate ``(x, y, z, l, w, h, yaw)``."""
        return self.kf.x[:DIM_Z, 0].copy()

    @property
    def velocity(self) -> np.ndarray:
        return self.kf.x[DIM_Z:, 0].copy()
