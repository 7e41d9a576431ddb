"""Coordinate frames of RZDG, defined once (see docs/dataset_format.md).

camera-rect: x right, y down, z forward.   LiDAR and IMU: x forward, y left, z up.
ENU: x east, y north, z up at a WGS84 origin.   WGS84: EPSG:4979 (lat_deg, lon_deg, h_m).
Compass heading (pose yaw_deg): 0 = North, clockwise.  ENU yaw: counter-clockwise from East.
All angles are radians unless the name ends in ``_deg``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

WGS84_GEODETIC_CRS = 'EPSG:4979'


# ---------------------------------------------------------------- rotations / rigid transforms
def _rotation(angle_rad, axis: int) -> np.ndarray:
    """Right-handed rotation about one axis; an array of angles gives (..., 3, 3)."""
    angle = np.asarray(angle_rad, dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    i, j = [k for k in range(3) if k != axis]
    out[..., axis, axis] = 1.0
    out[..., i, i], out[..., j, j] = c, c
    sign = -1.0 if axis == 1 else 1.0     # y: z -> x is the positive sense
    out[..., i, j], out[..., j, i] = -sign * s, sign * s
    return out


def rot_x(angle_rad) -> np.ndarray:
    return _rotation(angle_rad, 0)


def rot_y(angle_rad) -> np.ndarray:
    return _rotation(angle_rad, 1)


def rot_z(angle_rad) -> np.ndarray:
    return _rotation(angle_rad, 2)


def to_homogeneous(mat: np.ndarray) -> np.ndarray:
    """3x3 rotation or 3x4 rigid transform -> 4x4 matrix."""
    mat = np.asarray(mat, dtype=np.float64)
    out = np.eye(4)
    out[:mat.shape[0], :mat.shape[1]] = mat
    return out


def invert_rigid(mat4: np.ndarray) -> np.ndarray:
    """Inverse of a 4x4 rigid transform (rotation + translation)."""
    rot, trans = mat4[:3, :3], mat4[:3, 3]
    out = np.eye(4)
    out[:3, :3] = rot.T
    out[:3, 3] = -rot.T @ trans
    return out


def consecutive_motion(sensor_to_world: np.ndarray) -> np.ndarray:
    """(N, 4, 4) sensor -> world transforms of a sequence -> (N, 4, 4) transforms that take
    frame k-1's sensor coordinates into frame k's (the identity at k = 0): the ego motion as a
    tracker working in the sensor frame sees it."""
    mats = np.asarray(sensor_to_world, dtype=np.float64).reshape(-1, 4, 4)
    out = np.tile(np.eye(4), (len(mats), 1, 1))
    for k in range(1, len(mats)):
        out[k] = invert_rigid(mats[k]) @ mats[k - 1]
    return out


def apply_transform(mat4: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to (N, 3) points."""
    points = np.asarray(points, dtype=np.float64)
    return points @ mat4[:3, :3].T + mat4[:3, 3]


def wrap_angle_rad(angle_rad):
    """Wrap to [-pi, pi)."""
    return (np.asarray(angle_rad) + np.pi) % (2 * np.pi) - np.pi


# ---------------------------------------------------------------- headings
def compass_deg_to_enu_yaw_rad(heading_deg):
    """Compass heading (0 = North, clockwise) -> ENU yaw (0 = East, counter-clockwise)."""
    return wrap_angle_rad(np.pi / 2 - np.radians(heading_deg))


def enu_yaw_rad_to_compass_deg(yaw_rad):
    """ENU yaw -> compass heading in [0, 360)."""
    return np.degrees(np.pi / 2 - np.asarray(yaw_rad)) % 360.0


# ---------------------------------------------------------------- calibration
@dataclass
class Calibration:
    """Sensor calibration of one frame; matrices are 4x4 (P0 3x4)."""

    P0: np.ndarray               # camera-rect -> pixels, 3x4
    R0_rect: np.ndarray          # camera -> camera-rect, 4x4
    Tr_velo_to_cam: np.ndarray   # LiDAR -> camera, 4x4
    Tr_imu_to_velo: np.ndarray   # IMU -> LiDAR, 4x4
    extra: dict | None = None    # other keys kept verbatim (P1..P3)

    @property
    def lidar_to_cam_rect(self) -> np.ndarray:
        return self.R0_rect @ self.Tr_velo_to_cam

    @property
    def cam_rect_to_lidar(self) -> np.ndarray:
        return invert_rigid(self.lidar_to_cam_rect)

    @property
    def Tr_velo_to_imu(self) -> np.ndarray:
        return invert_rigid(self.Tr_imu_to_velo)

    @property
    def cam_rect_to_imu(self) -> np.ndarray:
        return self.Tr_velo_to_imu @ self.cam_rect_to_lidar

    @property
    def camera_lever_arm_m(self) -> np.ndarray:
        """(3,) camera-rect origin in the IMU frame (x forward, y left, z up): where the camera
        sits relative to the GNSS/INS reference point that the poses locate."""
        return self.cam_rect_to_imu[:3, 3].copy()

    @property
    def lidar_to_image(self) -> np.ndarray:
        """4x4 LiDAR -> homogeneous pixels (mmdet3d's ``lidar2img``)."""
        return to_homogeneous(self.P0) @ self.lidar_to_cam_rect

    def lidar_to_imu(self, points_lidar):
        return apply_transform(self.Tr_velo_to_imu, points_lidar)

    def imu_to_lidar(self, points_imu):
        return apply_transform(self.Tr_imu_to_velo, points_imu)

    def lidar_to_rect(self, points_lidar):
        return apply_transform(self.lidar_to_cam_rect, points_lidar)

    def rect_to_lidar(self, points_rect):
        return apply_transform(self.cam_rect_to_lidar, points_rect)

    def rect_to_imu(self, points_rect):
        return self.lidar_to_imu(self.rect_to_lidar(points_rect))

    def project_rect(self, points_rect) -> np.ndarray:
        """camera-rect (N, 3) -> pixels (N, 2); points must have z > 0."""
        pts = np.asarray(points_rect, dtype=np.float64)
        uvw = pts @ self.P0[:, :3].T + self.P0[:, 3]
        return uvw[:, :2] / uvw[:, 2:3]


# ---------------------------------------------------------------- boxes
def cam_yaw_to_lidar_yaw(rotation_y_rad, calib: Calibration):
    """KITTI rotation_y (around camera-rect y) -> LiDAR yaw (around z, from x)."""
    ry = np.asarray(rotation_y_rad, dtype=np.float64)
    heading_rect = np.stack([np.cos(ry), np.zeros_like(ry), -np.sin(ry)], axis=-1)
    heading_lidar = heading_rect.reshape(-1, 3) @ calib.cam_rect_to_lidar[:3, :3].T
    yaw = np.arctan2(heading_lidar[:, 1], heading_lidar[:, 0])
    return wrap_angle_rad(yaw).reshape(ry.shape)


def lidar_yaw_to_cam_yaw(yaw_rad, calib: Calibration):
    """Inverse of :func:`cam_yaw_to_lidar_yaw`."""
    yaw = np.asarray(yaw_rad, dtype=np.float64)
    heading_lidar = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=-1)
    heading_rect = heading_lidar.reshape(-1, 3) @ calib.lidar_to_cam_rect[:3, :3].T
    ry = np.arctan2(-heading_rect[:, 2], heading_rect[:, 0])
    return wrap_angle_rad(ry).reshape(yaw.shape)


def cam_boxes_to_lidar(boxes_cam, calib: Calibration) -> np.ndarray:
    """KITTI camera boxes (N, 7) ``x y z h w l ry`` (label order, bottom centre) ->
    mmdet3d LiDAR boxes (N, 7) ``x y z_bottom l w h yaw``."""
    boxes_cam = np.asarray(boxes_cam, dtype=np.float64).reshape(-1, 7)
    xyz = calib.rect_to_lidar(boxes_cam[:, 0:3])
    h, w, l = boxes_cam[:, 3], boxes_cam[:, 4], boxes_cam[:, 5]
    yaw = cam_yaw_to_lidar_yaw(boxes_cam[:, 6], calib)
    return np.column_stack([xyz, l, w, h, yaw])


def lidar_boxes_to_cam(boxes_lidar, calib: Calibration) -> np.ndarray:
    """Inverse of :func:`cam_boxes_to_lidar`: returns ``x y z h w l ry`` in camera-rect."""
    boxes_lidar = np.asarray(boxes_lidar, dtype=np.float64).reshape(-1, 7)
    xyz = calib.lidar_to_rect(boxes_lidar[:, 0:3])
    l, w, h = boxes_lidar[:, 3], boxes_lidar[:, 4], boxes_lidar[:, 5]
    ry = lidar_yaw_to_cam_yaw(boxes_lidar[:, 6], calib)
    return np.column_stack([xyz, h, w, l, ry])


def lidar_box_corners(boxes_lidar) -> np.ndarray:
    """(N, 7) LiDAR boxes -> (N, 8, 3) corners; first 4 on the bottom face."""
    boxes = np.asarray(boxes_lidar, dtype=np.float64).reshape(-1, 7)
    unit = np.array([[0.5, 0.5, 0], [0.5, -0.5, 0], [-0.5, -0.5, 0], [-0.5, 0.5, 0],
                     [0.5, 0.5, 1], [0.5, -0.5, 1], [-0.5, -0.5, 1], [-0.5, 0.5, 1]])
    local = unit[None] * boxes[:, None, 3:6]
    cos, sin = np.cos(boxes[:, 6]), np.sin(boxes[:, 6])
    x = local[..., 0] * cos[:, None] - local[..., 1] * sin[:, None]
    y = local[..., 0] * sin[:, None] + local[..., 1] * cos[:, None]
    return np.stack([x, y, local[..., 2]], axis=-1) + boxes[:, None, 0:3]


def points_in_lidar_boxes(points, boxes_lidar, margin_m: float = 0.0) -> np.ndarray:
    """(N, 3+) points, (M, 7) boxes -> (N, M) bool, True where the point is inside the box."""
    pts = np.asarray(points, dtype=np.float64)[:, :3]
    boxes = np.asarray(boxes_lidar, dtype=np.float64).reshape(-1, 7)
    rel = pts[:, None, :] - boxes[None, :, 0:3]
    cos, sin = np.cos(boxes[:, 6]), np.sin(boxes[:, 6])
    local_x = rel[..., 0] * cos + rel[..., 1] * sin
    local_y = -rel[..., 0] * sin + rel[..., 1] * cos
    return ((np.abs(local_x) <= boxes[:, 3] / 2 + margin_m)
            & (np.abs(local_y) <= boxes[:, 4] / 2 + margin_m)
            & (rel[..., 2] >= -margin_m) & (rel[..., 2] <= boxes[:, 5] + margin_m))


# ---------------------------------------------------------------- ego pose, ENU, WGS84
@dataclass(frozen=True)
class Pose:
    """Ego GNSS/INS pose as stored in oxts files (degrees; heading 0 = North, clockwise)."""

    lat_deg: float
    lon_deg: float
    alt_m: float
    roll_deg: float
    pitch_deg: float
    yaw_deg: float

    def as_array(self) -> np.ndarray:
        return np.array([self.lat_deg, self.lon_deg, self.alt_m,
                         self.roll_deg, self.pitch_deg, self.yaw_deg])

    @property
    def imu_to_enu_rotation(self) -> np.ndarray:
        """IMU -> ENU rotation Rz(yaw_enu) Ry(pitch) Rx(roll) (KITTI oxts conventions)."""
        return imu_to_enu_rotations(self.roll_deg, self.pitch_deg, self.yaw_deg)


def imu_to_enu_rotations(roll_deg, pitch_deg, yaw_deg) -> np.ndarray:
    """Rz(yaw_enu) Ry(pitch) Rx(roll) of oxts attitudes; arrays give (N, 3, 3)."""
    return (rot_z(compass_deg_to_enu_yaw_rad(yaw_deg)) @ rot_y(np.radians(pitch_deg))
            @ rot_x(np.radians(roll_deg)))


@lru_cache(maxsize=64)
def _enu_transformer(lat0_deg: float, lon0_deg: float, h0_m: float):
    from pyproj import Transformer
    pipeline = ('+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad '
                '+step +proj=cart +ellps=WGS84 '
                f'+step +proj=topocentric +ellps=WGS84 +lat_0={lat0_deg!r} +lon_0={lon0_deg!r} '
                f'+h_0={h0_m!r}')
    return Transformer.from_pipeline(pipeline)


class ENUFrame:
    """Local East-North-Up frame tangent to WGS84 at an origin; exact (pyproj topocentric)."""

    def __init__(self, lat0_deg: float, lon0_deg: float, h0_m: float = 0.0):
        self.origin = (float(lat0_deg), float(lon0_deg), float(h0_m))
        self._transformer = _enu_transformer(*self.origin)

    @classmethod
    def at_pose(cls, pose: Pose) -> 'ENUFrame':
        return cls(pose.lat_deg, pose.lon_deg, pose.alt_m)

    def from_wgs84(self, lat_deg, lon_deg, h_m=None) -> np.ndarray:
        """WGS84 -> (N, 3) ENU metres."""
        lat = np.atleast_1d(np.asarray(lat_deg, dtype=np.float64))
        lon = np.atleast_1d(np.asarray(lon_deg, dtype=np.float64))
        h = np.zeros_like(lat) if h_m is None else np.atleast_1d(np.asarray(h_m, np.float64))
        # the pipeline takes (lon, lat) in degrees after unitconvert
        e, n, u = self._transformer.transform(lon, lat, np.broadcast_to(h, lat.shape).copy())
        return np.column_stack([e, n, u])

    def to_wgs84(self, enu) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(N, 3) ENU metres -> (lat_deg, lon_deg, h_m), longitude wrapped to [-180, 180)."""
        enu = np.atleast_2d(np.asarray(enu, dtype=np.float64))
        lon, lat, h = self._transformer.transform(enu[:, 0], enu[:, 1], enu[:, 2],
                                                  direction='INVERSE')
        lon = (np.asarray(lon) + 180.0) % 360.0 - 180.0
        return np.asarray(lat), lon, np.asarray(h)

    def pose_to_enu(self, pose: Pose) -> np.ndarray:
        """4x4 IMU -> ENU transform of an ego pose expressed in this frame."""
        out = np.eye(4)
        out[:3, :3] = self.pose_rotation_in_frame(pose)
        out[:3, 3] = self.from_wgs84(pose.lat_deg, pose.lon_deg, pose.alt_m)[0]
        return out

    def poses_to_enu(self, poses) -> np.ndarray:
        """(N, 4, 4) IMU -> ENU transforms of many poses at once; equal to
        :meth:`pose_to_enu` of each (one pyproj call, numpy for the rotations)."""
        arr = np.array([p.as_array() for p in poses], dtype=np.float64).reshape(-1, 6)
        rot = imu_to_enu_rotations(arr[:, 3], arr[:, 4], arr[:, 5])
        here = _enu_axes_in_ecef(arr[:, 0], arr[:, 1])
        origin = _enu_axes_in_ecef(self.origin[0], self.origin[1])
        out = np.tile(np.eye(4), (len(arr), 1, 1))
        out[:, :3, :3] = origin.T @ here @ rot
        out[:, :3, 3] = self.from_wgs84(arr[:, 0], arr[:, 1], arr[:, 2])
        return out

    def pose_rotation_in_frame(self, pose: Pose) -> np.ndarray:
        """Pose rotation is relative to the local ENU at the pose; rotate it into this frame's
        ENU axes (they differ by meridian convergence and curvature away from the origin)."""
        here = _enu_axes_in_ecef(pose.lat_deg, pose.lon_deg)
        origin = _enu_axes_in_ecef(self.origin[0], self.origin[1])
        return origin.T @ here @ pose.imu_to_enu_rotation

    def pose_from_enu(self, imu_to_enu: np.ndarray) -> Pose:
        """Inverse of :meth:`pose_to_enu`: a 4x4 IMU -> this-ENU transform -> oxts pose."""
        lat, lon, h = self.to_wgs84(imu_to_enu[:3, 3])
        here = _enu_axes_in_ecef(lat[0], lon[0])
        origin = _enu_axes_in_ecef(self.origin[0], self.origin[1])
        rot_local = here.T @ origin @ imu_to_enu[:3, :3]
        roll_rad, pitch_rad, yaw_enu_rad = rotation_to_rpy(rot_local)
        return Pose(float(lat[0]), float(lon[0]), float(h[0]), float(np.degrees(roll_rad)),
                    float(np.degrees(pitch_rad)), float(enu_yaw_rad_to_compass_deg(yaw_enu_rad)))


def _enu_axes_in_ecef(lat_deg, lon_deg) -> np.ndarray:
    """Columns: east, north, up unit vectors of the local ENU at (lat, lon), in ECEF; arrays
    of positions give (N, 3, 3)."""
    lat, lon = np.radians(np.asarray(lat_deg, float)), np.radians(np.asarray(lon_deg, float))
    east = np.stack([-np.sin(lon), np.cos(lon), np.zeros_like(lon)], -1)
    north = np.stack([-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)], -1)
    up = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], -1)
    return np.stack([east, north, up], -1)


def rotation_to_rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """Inverse of Rz(yaw) Ry(pitch) Rx(roll): returns (roll, pitch, yaw) in radians."""
    pitch = np.arcsin(np.clip(-rot[2, 0], -1.0, 1.0))
    roll = np.arctan2(rot[2, 1], rot[2, 2])
    yaw = np.arctan2(rot[1, 0], rot[0, 0])
    return float(roll), float(pitch), float(yaw)


def lidar_points_to_wgs84(points_lidar, calib: Calibration, pose: Pose):
    """LiDAR-frame points of one frame -> WGS84 (lat_deg, lon_deg, h_m), exact 6-DoF."""
    enu = ENUFrame.at_pose(pose)
    pts_imu = calib.lidar_to_imu(np.atleast_2d(points_lidar))
    return enu.to_wgs84(pts_imu @ pose.imu_to_enu_rotation.T)
