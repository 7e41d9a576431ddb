"""RZDG-Sim: generated data is in the RZDG format and agrees with the geometry it came from."""
import hashlib
from pathlib import Path

import numpy as np
import pytest
from pyproj import Geod

from cli_lib import tool_main
from rzdg.format import RZDGRoot
from rzdg.sim import (SimConfig, build_scene, generate_dataset, make_rig, render_frame,
                      split_scenes)
from rzdg.sim.generator import scene_start
from rzdg.structures import frames as F

GEOD = Geod(ellps='WGS84')
SMALL = dict(preset='small', scenes=3, frames=3, seed=7, test_fraction=0.34,
             origin_lat_deg=48.77, origin_lon_deg=11.43, heading_deg=120.0)
NOISE_MARGIN_M = 3 * 0.02 + 2e-3      # LiDAR range noise is truncated at 3 sigma


@pytest.fixture(scope='module')
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp('sim') / 'data'
    summary = generate_dataset(out, progress=False, **SMALL)
    return out, SimConfig.from_preset(**SMALL), summary


def _hashes(root: Path) -> dict:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob('*')) if p.is_file()}


def _key_frames(root: RZDGRoot):
    """(scene index, frame index in the scene, frame id) of every labelled frame."""
    for name, seq in sorted(root.scenes().items()):
        for k, frame_id in enumerate(seq.frame_ids):
            if root.frame_dir(frame_id) == 'training' and root.has_labels(frame_id):
                yield int(name.split('_')[1]), k, frame_id


def _label_boxes_lidar(root, frame_id):
    calib = root.calib(frame_id)
    labels = root.labels(frame_id)
    boxes = F.cam_boxes_to_lidar(np.array([o.box_cam for o in labels]).reshape(-1, 7), calib)
    return calib, labels, boxes


def test_split_rule():
    assert split_scenes(10, 0.2, 0.1) == ['train'] * 7 + ['val'] * 2 + ['test']
    assert split_scenes(2, 0.2, 0.0) == ['train', 'val']
    assert split_scenes(1, 0.2, 0.0) == ['train']
    assert split_scenes(3, 0.2, 0.34) == ['train', 'val', 'test']


def test_readers_round_trip(dataset):
    out, config, summary = dataset
    root = RZDGRoot(out)
    scenes = root.scenes()
    assert sorted(scenes) == ['sim_0000', 'sim_0001', 'sim_0002']
    splits = {name: root.split(name) for name in ('train', 'val', 'test', 'seg_train', 'seg_val')}
    assert splits['train'] == scenes['sim_0000'].frame_ids
    assert splits['val'] == scenes['sim_0001'].frame_ids == splits['seg_val']
    assert splits['test'] == scenes['sim_0002'].frame_ids
    n_labels = 0
    for name, seq in scenes.items():
        geo_ids = {g.object_id for g in root.geo_gt(name)}
        assert geo_ids and np.allclose(np.diff(seq.timestamps_s), 0.1)
        for frame_id in seq.frame_ids:
            calib = root.calib(frame_id)
            points = root.lidar(frame_id)
            image = root.image(frame_id)
            pose = root.pose(frame_id)
            assert image.shape == (180, 320, 3) and points.shape[1] == 4 and len(points) > 1000
            assert np.allclose(calib.P0[0, 0], 160.0)   # 90 deg HFOV at 320 px
            assert 0 <= pose.yaw_deg < 360 and (points[:, 3] >= 0).all()
            if name == 'sim_0002':
                assert root.frame_dir(frame_id) == 'testing' and not root.has_labels(frame_id)
                continue
            labels = root.labels(frame_id)
            ids = root.track_ids(frame_id, len(labels))
            assert set(ids) <= geo_ids
            assert root.mask(frame_id).shape == image.shape[:2]
            n_labels += len(labels)
    assert n_labels == sum(summary['boxes'].values()) > 0


def test_lidar_points_on_ground_or_objects_and_inside_their_boxes(dataset):
    out, config, _ = dataset
    root = RZDGRoot(out)
    labelled_hits = 0
    for scene_index, k, frame_id in _key_frames(root):
        scene = build_scene(config, scene_index)
        calib, labels, boxes = _label_boxes_lidar(root, frame_id)
        points = root.lidar(frame_id)[:, :3].astype(np.float64)
        world = F.apply_transform(scene.imu_to_enu[k] @ calib.Tr_velo_to_imu, points)
        part = scene.parts.contains(world, NOISE_MARGIN_M)
        on_ground = np.abs(world[:, 2]) <= NOISE_MARGIN_M
        assert (on_ground | (part >= 0)).all(), 'points floating in free space'
        # every return on a labelled object lies in that object's 3D box
        label_of = {oid: j for j, oid in enumerate(root.track_ids(frame_id, len(labels)))}
        owner = np.where(part >= 0, scene.parts.owner[np.maximum(part, 0)], -1)
        inside = F.points_in_lidar_boxes(points, boxes, NOISE_MARGIN_M)
        for obj_index in np.unique(owner[(owner >= 0) & ~on_ground]):
            obj = scene.objects[obj_index]
            if obj.is_target and obj.object_id in label_of:
                sel = (owner == obj_index) & ~on_ground
                assert inside[sel, label_of[obj.object_id]].all()
                labelled_hits += sel.sum()
    assert labelled_hits > 50


def test_boxes_project_onto_masks_and_2d_boxes(dataset):
    out, _, _ = dataset
    root = RZDGRoot(out)
    checked = 0
    for _, _, frame_id in _key_frames(root):
        calib, labels, boxes = _label_boxes_lidar(root, frame_id)
        mask = root.mask(frame_id)
        height, width = mask.shape
        rows, cols = np.mgrid[:height, :width]
        covered = np.zeros((3,) + mask.shape, bool)
        for obj, corners in zip(labels, F.lidar_box_corners(boxes)):
            rect = calib.lidar_to_rect(corners)
            cls_index = 1 if obj.cls == 'road_beacon' else 2
            x1, y1, x2, y2 = obj.bbox2d
            box_px = (cols >= x1 - 1) & (cols <= x2 + 1) & (rows >= y1 - 1) & (rows <= y2 + 1)
            covered[cls_index] |= box_px
            if (rect[:, 2] > 0.05).all():
                uv = calib.project_rect(rect)
                expect = [max(uv[:, 0].min(), 0), max(uv[:, 1].min(), 0),
                          min(uv[:, 0].max(), width - 1), min(uv[:, 1].max(), height - 1)]
                assert np.allclose(obj.bbox2d, expect, atol=2e-3)
                checked += 1
            if obj.occluded == 0:
                assert (mask[box_px] == cls_index).any()
        for cls_index in (1, 2):
            pixels = mask == cls_index
            if pixels.any():
                assert (covered[cls_index] & pixels).sum() >= 0.99 * pixels.sum()
    assert checked > 10


def test_poses_start_at_origin_and_heading(dataset):
    out, config, _ = dataset
    root = RZDGRoot(out)
    for index, name in enumerate(sorted(root.scenes())):
        first = root.pose(root.scenes()[name].frame_ids[0])
        lat0, lon0 = scene_start(config, index)
        _, _, dist = GEOD.inv(lon0, lat0, first.lon_deg, first.lat_deg)
        assert dist < 5 * 0.02 * np.sqrt(2) + 1e-3
        assert abs((first.yaw_deg - config.heading_deg + 180) % 360 - 180) < 4 * 2.0
    assert (config.origin_lat_deg, config.origin_lon_deg) == scene_start(config, 0)
    _, _, spacing = GEOD.inv(*scene_start(config, 0)[::-1], *scene_start(config, 1)[::-1])
    assert abs(spacing - config.scene_spacing_m) < 0.5


def test_same_seed_same_bytes_other_seed_differs(dataset, tmp_path):
    out, _, _ = dataset
    generate_dataset(tmp_path / 'again', progress=False, workers=2, **SMALL)
    assert _hashes(out) == _hashes(tmp_path / 'again')
    generate_dataset(tmp_path / 'other', progress=False, **{**SMALL, 'seed': 8, 'scenes': 1})
    assert (tmp_path / 'other/training/lidar/000000.bin').read_bytes() != \
        (out / 'training/lidar/000000.bin').read_bytes()


def test_cli_and_existing_output_is_protected(tmp_path):
    main = tool_main('make_sim')
    (tmp_path / 'foreign.txt').write_text('keep me')
    assert main(['--out', str(tmp_path), '--preset', 'small', '--no-progress']) == 2
    assert (tmp_path / 'foreign.txt').read_text() == 'keep me'
    args = ['--out', str(tmp_path / 'cli'), '--preset', 'small', '--scenes', '1', '--frames',
            '1', '--no-progress', '--origin', '-10', '20', '--heading-deg', '10']
    assert main(args) == 0
    assert main(args) == 2 and main(args + ['--overwrite']) == 0
    assert abs(RZDGRoot(tmp_path / 'cli').pose('000000').lat_deg + 10) < 1e-5


def test_noise_model_statistics():
    config = SimConfig.from_preset('small', scenes=1, frames=600, gps_noise_m=0.05,
                                   heading_noise_deg=2.0)
    scene = build_scene(config, 0)
    enu = scene.enu
    true = np.array([p.as_array() for p in scene.true_poses])
    noisy = np.array([p.as_array() for p in scene.poses])
    err = enu.from_wgs84(noisy[:, 0], noisy[:, 1], noisy[:, 2]) - \
        enu.from_wgs84(true[:, 0], true[:, 1], true[:, 2])
    assert np.allclose(err.std(axis=0), 0.05, rtol=0.15) and np.abs(err.mean(0)).max() < 0.01
    head = (noisy[:, 5] - true[:, 5] + 180) % 360 - 180
    assert np.isclose(head.std(), 2.0, rtol=0.15)
    # a Gauss-Markov bias alone: slow (strongly correlated), with the configured spread
    biased = build_scene(SimConfig.from_preset('small', scenes=1, frames=600, gps_noise_m=0.0,
                                               heading_noise_deg=0.0, gps_bias_m=1.0,
                                               bias_tau_s=20.0), 0)
    noisy = np.array([p.as_array() for p in biased.poses])
    true = np.array([p.as_array() for p in biased.true_poses])
    err = biased.enu.from_wgs84(noisy[:, 0], noisy[:, 1]) - biased.enu.from_wgs84(true[:, 0],
                                                                                   true[:, 1])
    lag1 = np.corrcoef(err[:-1, 0], err[1:, 0])[0, 1]
    assert lag1 > 0.98 and 0.2 < err[:, 0].std() < 2.0


@pytest.mark.parametrize('lat, lon, heading', [(-33.87, 151.21, 200.0), (10.0, 20.0, 359.0),
                                               (0.5, 179.9999, 90.0)])
def test_anywhere_on_earth_zero_noise(tmp_path, lat, lon, heading):
    """Exact poses; label boxes taken to WGS84 through the oxts pose land on geo_gt."""
    opts = dict(preset='small', scenes=1, frames=24, key_every=6, seg_every=4, seed=3,
                origin_lat_deg=lat, origin_lon_deg=lon, heading_deg=heading, gps_noise_m=0.0,
                heading_noise_deg=0.0, image_noise=0.0)
    generate_dataset(tmp_path, progress=False, **opts)
    root = RZDGRoot(tmp_path)
    scene = build_scene(SimConfig.from_preset(**opts), 0)
    poses = [root.pose(f) for f in root.scenes()['sim_0000'].frame_ids]
    for k, (pose, true) in enumerate(zip(poses, scene.true_poses)):
        assert abs(pose.lat_deg - true.lat_deg) < 1e-9
        assert abs((pose.lon_deg - true.lon_deg + 180) % 360 - 180) < 1e-9
        assert abs((pose.yaw_deg - true.yaw_deg + 180) % 360 - 180) < 2e-6
        assert -180 <= pose.lon_deg < 180 and 0 <= pose.yaw_deg < 360
        assert np.allclose(scene.enu.pose_to_enu(pose), scene.imu_to_enu[k], atol=1e-4)
    assert abs((poses[0].yaw_deg - heading + 180) % 360 - 180) < 0.01
    if lon > 179:
        lons = np.array([p.lon_deg for p in poses])
        assert lons.max() > 179.9999 and lons.min() < -179.9999   # crossed the antimeridian
    geo = {g.object_id: g for g in root.geo_gt('sim_0000')}
    matched = 0
    for frame_id in root.split('train'):
        calib, labels, boxes = _label_boxes_lidar(root, frame_id)
        if not labels:
            continue
        lat2, lon2, _ = F.lidar_points_to_wgs84(boxes[:, :3], calib, root.pose(frame_id))
        for oid, la, lo in zip(root.track_ids(frame_id, len(labels)), lat2, lon2):
            _, _, dist = GEOD.inv(geo[oid].lon_deg, geo[oid].lat_deg, lo, la)
            assert dist < 0.01
            matched += 1
    assert matched > 5


def test_full_preset_frame():
    """The paper's sensor suite: 128 x 2048 LiDAR within 120 m, 1280x720 image, labels."""
    config = SimConfig.from_preset('full', scenes=1, frames=30, seed=1)
    scene = build_scene(config, 0)
    frame = render_frame(scene, make_rig(config), config, 25)
    assert frame.image.shape == (720, 1280, 3) and frame.mask.shape == (720, 1280)
    ranges = np.linalg.norm(frame.points[:, :3], axis=1)
    assert 60_000 < len(frame.points) <= 128 * 2048 and ranges.max() <= 120.0 + 0.07
    elevation_deg = np.degrees(np.arcsin(frame.points[:, 2] / ranges))
    assert -22.6 < elevation_deg.min() and elevation_deg.max() < 22.6
    assert frame.labels and all(np.linalg.norm(o.location_rect) < 101 for o in frame.labels)
