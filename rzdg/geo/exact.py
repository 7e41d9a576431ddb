"""Exact sensor-to-WGS84 transform: calibration extrinsics, full 6-DoF ego pose, WGS84
ellipsoid (pyproj), all through :mod:`rzdg.structures.frames`.

A scene's frames share one ENU frame (origin: the first pose) so that every observation can be
placed in one metric frame, averaged there, and converted to WGS84 once; the ENU frame is
pyproj's topocentric conversion, exact at any distance, and each pose's rotation is carried into
it with the meridian convergence (``ENUFrame.pose_rotation_in_frame``).  Longitudes come out in
[-180, 180), so scenes across the antimeridian and in the southern hemisphere need no care.
"""
from __future__ import annotations

import numpy as np

from rzdg.structures.frames import (Calibration, ENUFrame, Pose, apply_transform,
                                    consecutive_motion, lidar_points_to_wgs84)


def cam_to_wgs84(points_rect, calib: Calibration, pose: Pose):
    """camera-rect points (N, 3) of one frame -> (lat_deg, lon_deg, h_m) arrays, exact."""
    return lidar_points_to_wgs84(calib.rect_to_lidar(np.atleast_2d(points_rect)), calib, pose)


class SceneFrame:
    """The ENU frame of a scene and each frame's sensor -> ENU transform.

    ``poses`` and ``calibs``: one per frame (a single :class:`Calibration` is shared).
    """

    def __init__(self, poses: list[Pose], calibs, origin: Pose | None = None):
        if not poses:
            raise ValueError('a scene needs at least one pose')
        self.poses = list(poses)
        calibs = [calibs] * len(poses) if isinstance(calibs, Calibration) else list(calibs)
        if len(calibs) != len(poses):
            raise ValueError(f'{len(calibs)} calibrations for {len(poses)} poses')
        self.enu = ENUFrame.at_pose(origin or poses[0])
        imu_to_enu = self.enu.poses_to_enu(self.poses)
        self.imu_positions = imu_to_enu[:, :3, 3].copy()
        self.imu_to_enu = imu_to_enu
        cache, velo_to_imu, rect_to_imu = {}, [], []
        for calib in calibs:  # frames usually share one calibration: invert it once
            key = (calib.Tr_imu_to_velo.tobytes(), calib.Tr_velo_to_cam.tobytes(),
                   calib.R0_rect.tobytes())
            if key not in cache:
                cache[key] = (calib.Tr_velo_to_imu, calib.cam_rect_to_imu)
            velo_to_imu.append(cache[key][0])
            rect_to_imu.append(cache[key][1])
        self.rect_to_imu = np.array(rect_to_imu)
        self.lidar_to_enu = imu_to_enu @ np.array(velo_to_imu)
        self.rect_to_enu = imu_to_enu @ self.rect_to_imu

    def __len__(self):
        return len(self.poses)

    def lidar_motion(self) -> np.ndarray:
        """(N, 4, 4): frame k-1's LiDAR coordinates -> frame k's (identity at k = 0), the ego
        motion between frames from the poses (AB3DMOT's ego-motion compensation)."""
        return consecutive_motion(self.lidar_to_enu)

    def rect_to_enu_points(self, frame_idx: int, points_rect) -> np.ndarray:
        return apply_transform(self.rect_to_enu[frame_idx], np.atleast_2d(points_rect))

    def lidar_to_enu_points(self, frame_idx: int, points_lidar) -> np.ndarray:
        return apply_transform(self.lidar_to_enu[frame_idx], np.atleast_2d(points_lidar))

    def to_wgs84(self, enu):
        """(N, 3) scene-ENU metres -> (lat_deg, lon_deg, h_m)."""
        return self.enu.to_wgs84(enu)

    def from_wgs84(self, lat_deg, lon_deg, h_m=None) -> np.ndarray:
        return self.enu.from_wgs84(lat_deg, lon_deg, h_m)

    def pose_to_enu(self, pose: Pose) -> np.ndarray:
        """4x4 IMU -> scene-ENU transform of any pose (e.g. an averaged one)."""
        return self.enu.pose_to_enu(pose)
