"""Every coordinate-frame transform of rzdg.structures.frames, and its inverse."""
import numpy as np
import pytest
from pyproj import Geod

from rzdg.structures import frames as F

GEOD = Geod(ellps='WGS84')


def kitti_like_calib():
    """Camera 0.3 m ahead of and 0.2 m below the LiDAR, IMU 1 m behind it, slightly rotated."""
    axes = np.array([[0, -1, 0], [0, 0, -1], [1, 0, 0]], dtype=float)   # LiDAR -> camera axes
    velo_to_cam = np.eye(4)
    velo_to_cam[:3, :3] = F.rot_x(0.01) @ axes
    velo_to_cam[:3, 3] = axes @ np.array([-0.3, 0.0, 0.2])
    imu_to_velo = np.eye(4)
    imu_to_velo[:3, :3] = F.rot_z(0.005)
    imu_to_velo[:3, 3] = [-1.0, 0.0, -0.8]
    p0 = np.array([[700.0, 0, 640, 0], [0, 700.0, 360, 0], [0, 0, 1, 0]])
    return F.Calibration(P0=p0, R0_rect=F.to_homogeneous(F.rot_y(0.002)),
                         Tr_velo_to_cam=velo_to_cam, Tr_imu_to_velo=imu_to_velo)


def test_rotations_and_rigid_inverse():
    rng = np.random.default_rng(0)
    for _ in range(5):
        rot = F.rot_z(rng.uniform(-3, 3)) @ F.rot_y(rng.uniform(-1, 1)) @ F.rot_x(rng.normal())
        assert np.allclose(rot @ rot.T, np.eye(3)) and np.isclose(np.linalg.det(rot), 1)
        mat = F.to_homogeneous(np.column_stack([rot, rng.normal(size=3)]))
        assert np.allclose(F.invert_rigid(mat) @ mat, np.eye(4))
        roll, pitch, yaw = F.rotation_to_rpy(rot)
        assert np.allclose(F.rot_z(yaw) @ F.rot_y(pitch) @ F.rot_x(roll), rot)


@pytest.mark.parametrize('heading_deg, yaw_rad', [(0, np.pi / 2), (90, 0.0), (180, -np.pi / 2),
                                                  (270, -np.pi), (359, np.pi / 2 + np.radians(1))])
def test_compass_heading_to_enu_yaw(heading_deg, yaw_rad):
    got = F.compass_deg_to_enu_yaw_rad(heading_deg)
    assert np.isclose(np.cos(got), np.cos(yaw_rad)) and np.isclose(np.sin(got), np.sin(yaw_rad))
    assert np.isclose(F.enu_yaw_rad_to_compass_deg(got), heading_deg % 360)


def test_calibration_round_trips_and_axes():
    calib = kitti_like_calib()
    pts = np.random.default_rng(1).normal(size=(20, 3)) * 10
    assert np.allclose(calib.rect_to_lidar(calib.lidar_to_rect(pts)), pts)
    assert np.allclose(calib.imu_to_lidar(calib.lidar_to_imu(pts)), pts)
    assert np.allclose(calib.Tr_velo_to_imu @ calib.Tr_imu_to_velo, np.eye(4))
    # 10 m ahead of the LiDAR is ~9.7 m along camera z; it is 0.2 m above the camera, so it
    # projects on the principal column, above the principal point
    ahead = calib.lidar_to_rect([[10.0, 0, 0]])[0]
    assert ahead[2] == pytest.approx(9.7, abs=0.05) and abs(ahead[0]) < 0.1
    u, v = calib.project_rect([ahead])[0]
    assert u == pytest.approx(640, abs=2) and 320 < v < 360
    uvw = calib.lidar_to_image @ np.array([10.0, 0, 0, 1])
    assert np.allclose(uvw[:2] / uvw[2], calib.project_rect([ahead])[0])


def test_camera_lidar_boxes_round_trip():
    calib = kitti_like_calib()
    rng = np.random.default_rng(2)
    cam = np.column_stack([rng.uniform(-10, 10, 30), rng.uniform(1, 2, 30), rng.uniform(5, 60, 30),
                           rng.uniform(0.5, 2, (30, 3)), rng.uniform(-np.pi, np.pi, 30)])
    lidar = F.cam_boxes_to_lidar(cam, calib)
    back = F.lidar_boxes_to_cam(lidar, calib)
    assert np.allclose(back[:, :6], cam[:, :6])
    assert np.allclose(np.cos(back[:, 6] - cam[:, 6]), 1)
    # with ideal KITTI axes yaw_lidar = -ry - pi/2 (mmdet3d's convention)
    ideal = F.Calibration(P0=calib.P0, R0_rect=np.eye(4), Tr_imu_to_velo=np.eye(4),
                          Tr_velo_to_cam=F.to_homogeneous(np.array(
                              [[0, -1, 0], [0, 0, -1], [1, 0, 0]], float)))
    yaw = F.cam_yaw_to_lidar_yaw(cam[:, 6], ideal)
    assert np.allclose(np.cos(yaw - (-cam[:, 6] - np.pi / 2)), 1)


def test_box_corners_and_points_inside():
    box = np.array([[5.0, 1.0, -1.0, 2.0, 1.0, 1.5, np.pi / 2]])   # length along LiDAR y
    corners = F.lidar_box_corners(box)[0]
    assert np.allclose(corners[:, 0].min(), 4.5) and np.allclose(corners[:, 1].max(), 2.0)
    assert np.allclose(corners[:4, 2], -1.0) and np.allclose(corners[4:, 2], 0.5)
    pts = np.array([[5, 1.9, 0], [5.6, 1, 0], [5, 1, -1.1], [5, 1, -0.9]])
    assert F.points_in_lidar_boxes(pts, box)[:, 0].tolist() == [True, False, False, True]


@pytest.mark.parametrize('lat0, lon0', [(48.76, 11.42), (-33.87, 151.21), (0.0, 179.9995),
                                        (64.1, -21.9), (-54.8, -68.3)])
def test_enu_matches_pyproj_geodesics(lat0, lon0):
    enu = F.ENUFrame(lat0, lon0, 0.0)   # geodesics run on the ellipsoid (h = 0)
    for az_deg in (0, 45, 90, 200, 315):
        lon, lat, _ = GEOD.fwd(lon0, lat0, az_deg, 80.0)
        e, n, u = enu.from_wgs84(lat, lon, 0.0)[0]
        assert np.hypot(e, n) == pytest.approx(80.0, abs=2e-3)
        az_err_deg = (np.degrees(np.arctan2(e, n)) - az_deg + 180) % 360 - 180
        assert az_err_deg == pytest.approx(0, abs=1e-3)
        assert u == pytest.approx(-80.0 ** 2 / (2 * 6.37e6), abs=2e-4)   # curvature drop
        lat_b, lon_b, h_b = enu.to_wgs84([[e, n, u]])
        assert lat_b[0] == pytest.approx(lat, abs=1e-10)
        assert ((lon_b[0] - lon + 180) % 360 - 180) == pytest.approx(0, abs=1e-10)
        assert -180 <= lon_b[0] < 180 and h_b[0] == pytest.approx(0.0, abs=1e-6)


def test_pose_round_trip_in_distant_enu_frame():
    pose = F.Pose(-12.5, 179.99, 40.0, 1.5, -2.0, 359.5)
    frame = F.ENUFrame(-12.45, -179.98, 0.0)   # ~10 km away, across the antimeridian
    back = frame.pose_from_enu(frame.pose_to_enu(pose))
    assert back.lat_deg == pytest.approx(pose.lat_deg, abs=1e-10)
    assert back.lon_deg == pytest.approx(pose.lon_deg, abs=1e-10)
    assert back.alt_m == pytest.approx(pose.alt_m, abs=1e-6)
    assert back.roll_deg == pytest.approx(pose.roll_deg, abs=1e-8)
    assert back.pitch_deg == pytest.approx(pose.pitch_deg, abs=1e-8)
    assert ((back.yaw_deg - pose.yaw_deg + 180) % 360 - 180) == pytest.approx(0, abs=1e-8)


def test_lidar_point_to_wgs84_follows_heading():
    calib = F.Calibration(P0=np.eye(3, 4), R0_rect=np.eye(4), Tr_velo_to_cam=np.eye(4),
                          Tr_imu_to_velo=np.eye(4))
    pose = F.Pose(48.0, 11.0, 0.0, 0.0, 0.0, 90.0)   # on the ellipsoid, facing east
    lat, lon, h = F.lidar_points_to_wgs84([[20.0, 5.0, 0.0]], calib, pose)  # 20 ahead, 5 left
    dist_az = GEOD.inv(11.0, 48.0, lon[0], lat[0])
    assert dist_az[2] == pytest.approx(np.hypot(20, 5), abs=1e-3)
    assert dist_az[0] % 360 == pytest.approx(90 - np.degrees(np.arctan2(5, 20)), abs=1e-3)
