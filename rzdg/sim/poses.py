"""Sensor mounting, the GNSS/INS reference of a rig, the ego's true trajectory, and the GNSS/INS
error model.

The sensors sit at fixed mounts in the car's body frame (x forward, y left, z up; origin on the
ego's path, ``IMU_HEIGHT_M`` above the road).  A rig (``RIGS``) sets the camera's mounting yaw
and the lever arm, the camera's position relative to the GNSS/INS reference (the point the
poses locate): the reference sits at camera - lever arm, so a rig changes the poses and the
calibration's IMU extrinsics, never where the LiDAR and camera are.

True poses are exact: the IMU pose in the scene's ENU frame goes to WGS84 only through
:class:`rzdg.structures.frames.ENUFrame` (pyproj). The recorded (oxts) poses add, per frame k,

    position_k = true_k + b_k + w_k,        w_k ~ N(0, gps_noise_m^2) per E, N, U axis
    heading_k  = true_k + c_k + v_k,        v_k ~ N(0, heading_noise_deg^2)
    roll_k, pitch_k = true + N(0, attitude_noise_deg^2)

where b and c are first-order Gauss-Markov biases (a slow drift, as multipath / INS alignment
errors are): b_k = phi b_{k-1} + sqrt(1 - phi^2) sigma_b n_k with phi = exp(-dt / tau), started
from its stationary law N(0, sigma_b^2). sigma_b = gps_bias_m / heading_bias_deg (0 = no bias).
"""
from __future__ import annotations

import numpy as np

from rzdg.structures.frames import (Calibration, ENUFrame, Pose, invert_rigid, rot_z,
                                    to_homogeneous)

IMU_HEIGHT_M = 0.55                         # body origin (default GNSS/INS reference) above road
# mounting in the body frame: position m, yaw deg (sensors are level, so camera-rect y stays
# vertical and KITTI boxes stay exact)
LIDAR_MOUNT = ((1.05, 0.0, 1.40), 0.3)      # roof, 1.95 m above the road
CAMERA_MOUNT = ((1.60, 0.06, 0.95), -0.2)   # behind the windscreen, 1.50 m above the road
# Rigs (SimConfig.rig): the camera's mounting yaw (deg) and lever arm (m, camera relative to the
# GNSS/INS reference).  'default': the reference at the body origin; 'paper': the paper's
# assumptions, the poses are the camera's (zero lever arm) and it looks along the heading.
RIGS = {'default': dict(camera_yaw_deg=CAMERA_MOUNT[1], lever_arm_m=CAMERA_MOUNT[0]),
        'paper': dict(camera_yaw_deg=0.0, lever_arm_m=(0.0, 0.0, 0.0))}
# camera optical axes (x right, y down, z forward) in a level body frame (x fwd, y left, z up)
_BODY_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def mount_transform(mount, optical=False) -> np.ndarray:
    """4x4 sensor -> IMU transform of a mount."""
    (x, y, z), yaw_deg = mount
    out = np.eye(4)
    out[:3, :3] = rot_z(np.radians(yaw_deg))
    if optical:
        out[:3, :3] = out[:3, :3] @ _BODY_FROM_OPTICAL
    out[:3, 3] = (x, y, z)
    return out


def rig_geometry(rig: str = 'default', lever_arm_m=None):
    """``(camera mount, reference_m)`` of a rig: the camera's body-frame mount (position m, yaw
    deg) and the GNSS/INS reference's body-frame position (3,), at camera - lever arm;
    ``lever_arm_m`` replaces the rig's."""
    if rig not in RIGS:
        raise ValueError(f'unknown rig {rig!r}, expected one of {tuple(RIGS)}')
    lever = RIGS[rig]['lever_arm_m'] if lever_arm_m is None else tuple(lever_arm_m)
    position = CAMERA_MOUNT[0]
    reference = tuple(float(c - v) for c, v in zip(position, lever))
    return (position, RIGS[rig]['camera_yaw_deg']), reference


def make_calibration(width: int, height: int, hfov_deg: float, cam_mount=CAMERA_MOUNT,
                     reference_m=(0.0, 0.0, 0.0)) -> Calibration:
    """P0 from image size and horizontal FOV (square pixels, principal point at the centre);
    extrinsics from the LiDAR and camera mounts, the IMU frame at the GNSS/INS reference
    ``reference_m`` (body frame, :func:`rig_geometry`)."""
    focal = width / 2.0 / np.tan(np.radians(hfov_deg) / 2)
    p0 = np.array([[focal, 0.0, width / 2.0, 0.0], [0.0, focal, height / 2.0, 0.0],
                   [0.0, 0.0, 1.0, 0.0]])
    imu_from_body = np.eye(4)
    imu_from_body[:3, 3] = -np.asarray(reference_m, dtype=np.float64)
    imu_from_lidar = imu_from_body @ mount_transform(LIDAR_MOUNT)
    imu_from_cam = imu_from_body @ mount_transform(cam_mount, optical=True)
    return Calibration(P0=p0, R0_rect=np.eye(4),
                       Tr_velo_to_cam=invert_rigid(imu_from_cam) @ imu_from_lidar,
                       Tr_imu_to_velo=invert_rigid(imu_from_lidar), extra={})


def true_trajectory(layout, n_frames: int, dt_s: float,
                    reference_m=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(F, 4, 4) IMU -> ENU transforms along the ego's path (level, on the road), the IMU frame
    at the GNSS/INS reference ``reference_m`` of the body frame."""
    t = np.arange(n_frames) * dt_s
    accel = layout.accel_mps2
    t_stop = np.inf if accel >= 0 else 0.7 * layout.speed_mps / -accel
    tc = np.minimum(t, t_stop)           # never slow below 30 % of the initial speed
    s = layout.speed_mps * tc + 0.5 * accel * tc ** 2 + (t - tc) * (layout.speed_mps
                                                                   + accel * tc)
    eps = 0.05
    xy, _ = layout.road.point(s, layout.ego_offset(s))
    ahead, _ = layout.road.point(s + eps, layout.ego_offset(s + eps))
    behind, _ = layout.road.point(s - eps, layout.ego_offset(s - eps))
    yaw = np.arctan2(ahead[:, 1] - behind[:, 1], ahead[:, 0] - behind[:, 0])
    out = np.repeat(np.eye(4)[None], n_frames, axis=0)
    out[:, :3, :3] = rot_z(yaw)
    out[:, 0, 3], out[:, 1, 3], out[:, 2, 3] = xy[:, 0], xy[:, 1], IMU_HEIGHT_M
    out[:, :3, 3] += out[:, :3, :3] @ np.asarray(reference_m, dtype=np.float64)
    return out


def _gauss_markov(rng, n, sigma, dt_s, tau_s, dims):
    if sigma <= 0:
        return np.zeros((n, dims))
    phi = np.exp(-dt_s / tau_s)
    out = np.empty((n, dims))
    out[0] = rng.normal(0.0, sigma, dims)
    for k in range(1, n):
        out[k] = phi * out[k - 1] + np.sqrt(1 - phi ** 2) * sigma * rng.normal(0.0, 1.0, dims)
    return out


def noisy_poses(imu_to_enu: np.ndarray, enu: ENUFrame, config, rng) -> list[Pose]:
    """Recorded GNSS/INS poses: the error model of the module docstring."""
    n, dt = len(imu_to_enu), 1.0 / config.frame_rate_hz
    pos_err = rng.normal(0.0, 1.0, (n, 3)) * config.gps_noise_m
    pos_err += _gauss_markov(rng, n, config.gps_bias_m, dt, config.bias_tau_s, 3)
    head_err = rng.normal(0.0, 1.0, n) * config.heading_noise_deg
    head_err += _gauss_markov(rng, n, config.heading_bias_deg, dt, config.bias_tau_s, 1)[:, 0]
    att_err = rng.normal(0.0, 1.0, (n, 2)) * config.attitude_noise_deg
    poses = []
    for k in range(n):
        moved = imu_to_enu[k].copy()
        moved[:3, 3] += pos_err[k]
        pose = enu.pose_from_enu(moved)
        poses.append(Pose(pose.lat_deg, pose.lon_deg, pose.alt_m, pose.roll_deg + att_err[k, 0],
                          pose.pitch_deg + att_err[k, 1], (pose.yaw_deg + head_err[k]) % 360.0))
    return poses


def true_poses(imu_to_enu: np.ndarray, enu: ENUFrame) -> list[Pose]:
    return [enu.pose_from_enu(m) for m in imu_to_enu]


def sensor_to_enu(imu_to_enu: np.ndarray, calib: Calibration) -> tuple[np.ndarray, np.ndarray]:
    """LiDAR -> ENU and camera (optical) -> ENU transforms of one frame."""
    lidar = imu_to_enu @ calib.Tr_velo_to_imu
    cam = lidar @ invert_rigid(to_homogeneous(calib.Tr_velo_to_cam))
    return lidar, cam
