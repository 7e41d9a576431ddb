"""The constant-velocity Kalman filter of :mod:`rzdg.tracking.motion` for all tracks at once.

Same model and AB3DMOT yaw handling as :class:`~rzdg.tracking.motion.ConstantVelocityKF`
(filterpy, the reference; ``tests/test_tracking.py`` checks equality to 1e-9), in vectorised
numpy.  F, Q, R and P0 couple each centre coordinate only with its own velocity, so P stays
block diagonal: per track, 7 variances of the measured states (``var``), 3 position-velocity
covariances (``cov``) and 3 velocity variances (``vvar``); predict and update (filterpy's
Joseph form) are elementwise on those blocks.
"""
from __future__ import annotations

import numpy as np

from rzdg.tracking.motion import DIM_X, DIM_Z, YAW, KFParams

_TWO_PI = 2 * np.pi


def wrap(angle):
    """Angles to [-pi, pi), as :func:`rzdg.tracking.motion._wrap`."""
    return (angle + np.pi) % _TWO_PI - np.pi


class BatchedCVKF:
    """States ``x`` (T, 10) and covariance blocks of T tracks; rows are tracks."""

    def __init__(self, params: KFParams = KFParams()):
        self.params = params
        self._q = params.process_std ** 2
        self._qv = params.process_vel_std ** 2
        self._r_size = params.meas_std ** 2
        self._r_yaw = params.meas_yaw_std_rad ** 2
        self.x = np.zeros((0, DIM_X))
        self.var = np.zeros((0, DIM_Z))
        self.cov = np.zeros((0, 3))
        self.vvar = np.zeros((0, 3))

    def __len__(self):
        return len(self.x)

    def add(self, boxes):
        """Start a track per box (N, 7): P0 as the reference filter, zero velocity."""
        boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, DIM_Z)
        n = len(boxes)
        x = np.zeros((n, DIM_X))
        x[:, :DIM_Z] = boxes
        x[:, YAW] = wrap(x[:, YAW])
        p = self.params
        self.x = np.concatenate([self.x, x])
        self.var = np.concatenate([self.var, np.full((n, DIM_Z), p.init_std ** 2)])
        self.cov = np.concatenate([self.cov, np.zeros((n, 3))])
        self.vvar = np.concatenate([self.vvar, np.full((n, 3), p.init_vel_std ** 2)])

    def keep(self, mask):
        """Drop the tracks where ``mask`` is False."""
        self.x, self.var, self.cov, self.vvar = (
            self.x[mask], self.var[mask], self.cov[mask], self.vvar[mask])

    def predict(self, dt: float = 1.0):
        """x = F x, P = F P F' + Q dt for every track."""
        vel, cov, vvar = self.x[:, DIM_Z:], self.cov, self.vvar
        self.x[:, :3] += dt * vel
        self.var[:, :3] += dt * (2 * cov + dt * vvar)
        self.var += self._q * dt
        self.cov += dt * vvar
        self.vvar += self._qv * dt
        self.x[:, YAW] = wrap(self.x[:, YAW])

    def measurement_var(self, ranges) -> np.ndarray:
        """(N,) position measurement variance of detections at ``ranges`` metres."""
        p = self.params
        ranges = np.asarray(ranges, dtype=np.float64)
        return (p.meas_std + p.meas_std_per_m * ranges) ** 2 if p.meas_std_per_m else \
            np.full(ranges.shape, p.meas_std ** 2)

    def update(self, rows, boxes, ranges):
        """Kalman update of tracks ``rows`` with one box (N, 7) each, detected at ``ranges``."""
        rows = np.asarray(rows, dtype=np.int64)
        if not len(rows):
            return
        z = np.asarray(boxes, dtype=np.float64).reshape(-1, DIM_Z)
        x, var, cov, vvar = self.x[rows], self.var[rows], self.cov[rows], self.vvar[rows]
        # AB3DMOT orientation correction: the measured yaw within 90 degrees of the predicted
        pred_yaw = x[:, YAW]
        diff = wrap(z[:, YAW] - pred_yaw)
        diff = np.where(np.abs(diff) > np.pi / 2, wrap(diff + np.pi), diff)
        y = z - x[:, :DIM_Z]
        y[:, YAW] = (pred_yaw + diff) - pred_yaw
        r = np.empty_like(var)
        r[:, :3] = self.measurement_var(ranges)[:, None]
        r[:, 3:6] = self._r_size
        r[:, YAW] = self._r_yaw
        s = var + r
        k = var / s                     # gain of the measured states
        kv = cov / s[:, :3]             # gain of the velocities
        x[:, :DIM_Z] += k * y
        x[:, DIM_Z:] += kv * y[:, :3]
        x[:, YAW] = wrap(x[:, YAW])
        one_k = 1 - k[:, :3]
        # Joseph form (I - KH) P (I - KH)' + K R K', per 2x2 position-velocity block
        new_vvar = vvar - 2 * kv * cov + kv * kv * var[:, :3] + r[:, :3] * kv * kv
        new_cov = one_k * (cov - kv * var[:, :3]) + r[:, :3] * k[:, :3] * kv
        var_new = (1 - k) ** 2 * var + r * k * k
        self.x[rows], self.var[rows], self.cov[rows], self.vvar[rows] = \
            x, var_new, new_cov, new_vvar

    def boxes(self) -> np.ndarray:
        return self.x[:, :DIM_Z]

    def covariance(self, row: int) -> np.ndarray:
        """The full 10x10 P of one track (to compare with the reference filter)."""
        p = np.diag(np.concatenate([self.var[row], self.vvar[row]]))
        for i in range(3):
            p[i, DIM_Z + i] = p[DIM_Z + i, i] = self.cov[row, i]
        return p
