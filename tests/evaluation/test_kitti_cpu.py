"""CPU KITTI evaluation: rotated IoU vs shapely, equality with mmdet3d's (GPU-tested) numbers,
RZDG classes on crafted cases, and RZDGKittiMetric on fake data samples."""
import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch
from shapely.geometry import Polygon

from rzdg.format import read_label
from rzdg.evaluation import (KITTI_PROTOCOL, RZDG_PROTOCOL, RZDGKittiMetric, bev_overlap_cpu,
                             box3d_overlap_cpu, do_eval_cpu, eval_class_cpu, kitti_eval_cpu)
from rzdg.evaluation.kitti_cpu import _make_clean_data
from rzdg.structures.frames import (Calibration, cam_boxes_to_lidar, lidar_box_corners,
                                    to_homogeneous)

DATA = Path(__file__).resolve().parents[1] / 'data' / 'kitti_eval'
CASE = json.loads((DATA / 'mmdet3d_test_case.json').read_text())
# camera-rect <- LiDAR as a pure axis permutation: BEV geometry maps rigidly between the frames
AXES = Calibration(P0=np.array([[721.5, 0, 609.6, 0], [0, 721.5, 172.9, 0], [0, 0, 1, 0]]),
                   R0_rect=np.eye(4),
                   Tr_velo_to_cam=to_homogeneous([[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0]]),
                   Tr_imu_to_velo=np.eye(4))


def _arrays(anno):
    return {k: np.array(v) for k, v in anno.items()}


# ---------------------------------------------------------------- IoU vs shapely
def _random_cam_boxes(rng, n):
    """(n, 7) camera boxes ``x y z h w l ry`` (label order) in a small area, so many overlap."""
    xyz = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(0.5, 2.0, n), rng.uniform(5, 11, n)])
    hwl = np.column_stack([rng.uniform(0.5, 2, n), rng.uniform(0.3, 2, n), rng.uniform(0.3, 4, n)])
    return np.column_stack([xyz, hwl, rng.uniform(-math.pi, math.pi, n)])


def _footprints_and_heights(boxes_cam):
    """Polygons (LiDAR x-y) and [z_bottom, z_top] of camera boxes, via rzdg.structures.frames."""
    lidar = cam_boxes_to_lidar(boxes_cam, AXES)
    corners = lidar_box_corners(lidar)
    polys = [Polygon(c[:4, :2]) for c in corners]
    return polys, np.column_stack([lidar[:, 2], lidar[:, 2] + lidar[:, 5]])


def _bev(boxes_cam):      # x z l w ry, the layout mmdet3d's rotate_iou_gpu_eval takes
    return boxes_cam[:, [0, 2, 5, 4, 6]]


def _anno_order(boxes_cam):   # x y z l h w ry, the layout of mmdet3d's kitti annos
    return boxes_cam[:, [0, 1, 2, 5, 3, 4, 6]]


def test_bev_overlap_matches_shapely():
    rng = np.random.default_rng(0)
    a, b = _random_cam_boxes(rng, 30), _random_cam_boxes(rng, 25)
    # the cases mmcv's float32 kernel alone gets wrong: nearly parallel edges
    b[:5] = a[:5]
    b[5:8] = a[5:8] + [0, 0, 0, 0, 0, 0, math.pi]     # same footprint, heading flipped
    b[8:12] = a[8:12].astype(np.float32)              # a prediction that went through float32
    b[12:15] = a[12:15] + 1e-6
    b[15:18, [0, 2]] = a[15:18, [0, 2]] + 0.4 * np.column_stack(
        [np.cos(a[15:18, 6]), -np.sin(a[15:18, 6])])   # same yaw, shifted along the length
    b[15:18, 3:] = a[15:18, 3:]
    b[18:20] = a[18:20, [0, 1, 2, 3, 5, 4, 6]] + [0, 0, 0, 0, 0, 0, math.pi / 2]  # w, l swapped
    pa, _ = _footprints_and_heights(a)
    pb, _ = _footprints_and_heights(b)
    inter = np.array([[p.intersection(q).area for q in pb] for p in pa])
    area_a, area_b = np.array([p.area for p in pa]), np.array([q.area for q in pb])
    iou = inter / (area_a[:, None] + area_b[None, :] - inter)
    assert (iou > 0.05).sum() > 50, 'the random set should have many overlapping pairs'
    np.testing.assert_allclose(bev_overlap_cpu(_bev(a), _bev(b)), iou, atol=2e-5)
    np.testing.assert_allclose(bev_overlap_cpu(_bev(a), _bev(b), 0), inter / area_a[:, None],
                               atol=2e-5)
    np.testing.assert_allclose(bev_overlap_cpu(_bev(a), _bev(b), 1), inter / area_b[None],
                               atol=2e-5)
    np.testing.assert_allclose(bev_overlap_cpu(_bev(a), _bev(b), 2), inter, atol=1e-4)
    assert bev_overlap_cpu(_bev(a), np.zeros((0, 5))).shape == (30, 0)


def test_bev_overlap_exact_for_nearly_parallel_pairs():
    """Predictions almost equal to their GT, or sharing its yaw: mmcv's float32 kernel alone is
    wrong for several percent of such pairs, the exact fallback must not be."""
    rng = np.random.default_rng(9)
    n = 300
    a = _random_cam_boxes(rng, n)
    a[:, 0] += np.arange(n) % 20 * 8.0 - 80                    # pairs on an 8 m grid
    a[:, 2] += np.arange(n) // 20 * 8.0
    b = a.astype(np.float32).astype(np.float64)                # float32 round trip
    b[100:200] += rng.normal(0, 1e-6, (100, 7))
    shift = rng.uniform(-0.5, 0.5, 100)                        # same yaw, moved lengthwise
    b[200:, 0] += shift * np.cos(a[200:, 6])
    b[200:, 2] -= shift * np.sin(a[200:, 6])
    polys_a, _ = _footprints_and_heights(a)
    polys_b, _ = _footprints_and_heights(b)
    expected = np.array([p.intersection(q).area / p.union(q).area
                         for p, q in zip(polys_a, polys_b)])
    got = bev_overlap_cpu(_bev(a), _bev(b))
    np.testing.assert_allclose(np.diag(got), expected, atol=2e-5)


_SIMULATED_GPU_IOU = """
import importlib.util, sys
import numpy as np
spec = importlib.util.spec_from_file_location('rotate_iou', sys.argv[1])
module = importlib.util.module_from_spec(spec)
spec.loader.exec_module(module)
a, b = np.load(sys.argv[2]), np.load(sys.argv[3])
np.save(sys.argv[4], np.stack([module.rotate_iou_gpu_eval(a, b, c) for c in (-1, 2)]))
"""


def test_bev_overlap_equals_mmdet3d_gpu_kernel_run_in_cuda_simulator(tmp_path):
    """mmdet3d's own numba.cuda kernel, run on the CPU by numba's CUDA simulator, on generic
    boxes (near-parallel pairs are left out: there the float32 GPU kernel itself is wrong)."""
    import importlib.util
    import os
    import subprocess
    import sys
    kernel = (Path(importlib.util.find_spec('mmdet3d').submodule_search_locations[0])
              / 'evaluation' / 'functional' / 'kitti_utils' / 'rotate_iou.py')
    rng = np.random.default_rng(8)
    a, b = _bev(_random_cam_boxes(rng, 14)), _bev(_random_cam_boxes(rng, 12))
    np.save(tmp_path / 'a.npy', a)
    np.save(tmp_path / 'b.npy', b)
    subprocess.run([sys.executable, '-c', _SIMULATED_GPU_IOU, str(kernel), str(tmp_path / 'a.npy'),
                    str(tmp_path / 'b.npy'), str(tmp_path / 'gpu.npy')], check=True,
                   env={**os.environ, 'NUMBA_ENABLE_CUDASIM': '1'}, timeout=120)
    gpu_iou, gpu_inter = np.load(tmp_path / 'gpu.npy')
    assert (gpu_iou > 0.05).sum() > 15
    np.testing.assert_allclose(bev_overlap_cpu(a, b), gpu_iou, atol=1e-5)
    np.testing.assert_allclose(bev_overlap_cpu(a, b, 2), gpu_inter, atol=1e-4)


def test_3d_overlap_matches_shapely_with_y_down_bottom_centres():
    rng = np.random.default_rng(1)
    a, b = _random_cam_boxes(rng, 20), _random_cam_boxes(rng, 20)
    b[:6, :3] = a[:6, :3]                    # same bottom centre, different heights
    pa, za = _footprints_and_heights(a)
    pb, zb = _footprints_and_heights(b)
    expected = np.zeros((20, 20))
    for i, p in enumerate(pa):
        for j, q in enumerate(pb):
            dz = max(0.0, min(za[i, 1], zb[j, 1]) - max(za[i, 0], zb[j, 0]))
            inter = p.intersection(q).area * dz
            vol_a, vol_b = p.area * (za[i, 1] - za[i, 0]), q.area * (zb[j, 1] - zb[j, 0])
            expected[i, j] = inter / (vol_a + vol_b - inter)
    assert (expected > 0.05).sum() > 15
    np.testing.assert_allclose(box3d_overlap_cpu(_anno_order(a), _anno_order(b)), expected,
                               atol=2e-5)


# ---------------------------------------------------------------- same numbers as mmdet3d
def test_clean_data_matches_mmdet3d_on_kitti_classes():
    from mmdet3d.evaluation.functional.kitti_utils.eval import clean_data
    rng = np.random.default_rng(2)
    names = np.array(['Car', 'Van', 'Pedestrian', 'Person_sitting', 'Cyclist', 'DontCare',
                      'Truck'])
    n_gt, n_dt = 400, 100
    y1 = rng.integers(100, 200, n_gt + n_dt).astype(np.float64)
    height = rng.choice([20.0, 24.5, 25.0, 25.5, 39.0, 40.0, 41.0, 60.0], y1.size)  # at the limits
    bbox = np.column_stack([np.zeros_like(y1), y1, np.ones_like(y1), y1 + height])
    gt = dict(name=rng.choice(names, n_gt), bbox=bbox[:n_gt], occluded=rng.integers(0, 4, n_gt),
              truncated=rng.choice([0.0, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.9], n_gt))
    dt = dict(name=rng.choice(names[[0, 2, 4]], n_dt), bbox=bbox[n_gt:])
    mine = _make_clean_data(KITTI_PROTOCOL)
    for cls in range(3):     # mmdet3d's clean_data knows Car, Pedestrian, Cyclist only
        for difficulty in range(3):
            ref = clean_data(gt, dt, cls, difficulty)
            got = mine(gt, dt, cls, difficulty)
            assert got[:3] == (ref[0], list(ref[1]), list(ref[2]))
            np.testing.assert_array_equal(np.reshape(got[3], (-1, 4)), np.reshape(ref[3], (-1, 4)))


def test_do_eval_and_eval_class_equal_mmdet3d_expected_values():
    gt, dt = _arrays(CASE['gt_anno']), _arrays(CASE['dt_anno'])
    min_overlaps = np.array(CASE['min_overlaps'])
    got = do_eval_cpu([gt], [dt], CASE['current_classes'], min_overlaps,
                      ['bbox', 'bev', '3d', 'aos'])
    order = ['AP11_bbox', 'AP11_bev', 'AP11_3d', 'AP11_aos',
             'AP40_bbox', 'AP40_bev', 'AP40_3d', 'AP40_aos']
    for name, value in zip(order, got):
        np.testing.assert_allclose(value, CASE['expected_do_eval'][name], atol=1e-6,
                                   err_msg=name)

    ret = eval_class_cpu([gt], [dt], CASE['current_classes'], [0, 1, 2], 0, min_overlaps,
                         True, 1)
    expected = CASE['expected_eval_class']
    assert np.isclose(ret['recall'].sum(), expected['recall_sum'])
    assert np.isclose(ret['precision'].sum(), expected['precision_sum'])
    assert np.isclose(ret['orientation'].sum(), expected['orientation_sum'])


def test_kitti_eval_cpu_equals_mmdet3d_kitti_eval_values():
    gt, dt = _arrays(CASE['gt_anno']), _arrays(CASE['dt_anno'])
    _, ret = kitti_eval_cpu([gt], [dt], CASE['current_classes'], protocol='kitti')
    for key, value in CASE['expected_kitti_eval'].items():
        assert np.isclose(ret[key], value), key
    assert 'KITTI/Pedestrian_3D_AP40_moderate_strict' in ret
    assert 'KITTI/Car_BEV_AP11_hard_loose' in ret


def _kitti_000000_info():
    """mmdet3d-style info of KITTI frame 000000 (the frame of mmdet3d's kitti_infos_train.pkl)."""
    calib = {}
    for line in (DATA / 'kitti_000000_calib.txt').read_text().splitlines():
        if line and not line.startswith('#'):
            key, *values = line.split()
            calib[key.rstrip(':')] = np.array(values, dtype=np.float64)
    r0 = to_homogeneous(calib['R0_rect'].reshape(3, 3))
    lidar2cam = r0 @ to_homogeneous(calib['Tr_velo_to_cam'].reshape(3, 4))
    cam2img = to_homogeneous(calib['P2'].reshape(3, 4))
    fields = (DATA / 'kitti_000000_label.txt').read_text().split()
    v = np.array(fields[1:], dtype=np.float64)
    h, w, l = v[7:10]
    height, width = CASE['metric_image_hw']
    instance = dict(bbox=v[3:7].tolist(), bbox_label=0, bbox_3d=[*v[10:13], l, h, w, v[13]],
                    bbox_label_3d=0, truncated=v[0], occluded=int(v[1]), alpha=v[2], score=0.0,
                    difficulty=0)
    info = dict(sample_idx=0, instances=[instance],
                images={'CAM2': dict(img_path='000000.png', height=height, width=width,
                                     cam2img=cam2img.tolist(), lidar2cam=lidar2cam.tolist())})
    classes = ['Pedestrian', 'Cyclist', 'Car', 'Van', 'Truck', 'Person_sitting', 'Tram', 'Misc']
    return dict(metainfo=dict(categories={c: i for i, c in enumerate(classes)}), data_list=[info])


def _data_sample(idx, boxes_3d, labels, scores, boxes_2d=None):
    from mmengine.structures import InstanceData
    from mmdet3d.structures import Det3DDataSample
    sample = Det3DDataSample()
    pred_3d = InstanceData()
    pred_3d.bboxes_3d = boxes_3d
    pred_3d.scores_3d = torch.tensor(scores, dtype=torch.float32)
    pred_3d.labels_3d = torch.tensor(labels)
    sample.pred_instances_3d = pred_3d
    pred_2d = InstanceData()
    if boxes_2d is not None:
        pred_2d.bboxes = torch.tensor(boxes_2d, dtype=torch.float32)
        pred_2d.scores = torch.tensor(scores, dtype=torch.float32)
        pred_2d.labels = torch.tensor(labels)
    sample.pred_instances = pred_2d
    out = sample.to_dict()
    out['sample_idx'] = idx
    return out


def test_metric_equals_mmdet3d_kitti_metric_on_kitti_000000(tmp_path):
    import mmengine
    from mmdet3d.structures import LiDARInstance3DBoxes
    mmengine.dump(_kitti_000000_info(), tmp_path / 'infos.pkl')
    metric = RZDGKittiMetric(str(tmp_path / 'infos.pkl'), metric='bbox', protocol='kitti')
    metric.dataset_meta = dict(classes=['Pedestrian', 'Cyclist', 'Car'])
    boxes = LiDARInstance3DBoxes(torch.tensor([CASE['metric_pred_lidar_box']]))
    metric.process([{}], [_data_sample(0, boxes, [0], [0.9], [CASE['metric_pred_2d_box']])])
    ret = metric.compute_metrics(metric.results)
    for key, value in {**CASE['expected_metric'], **CASE['expected_metric_2d_head']}.items():
        assert np.isclose(ret[key], value), (key, ret[key])


# ---------------------------------------------------------------- RZDG classes, crafted cases
def _crafted(rng, n_frames=5, per_class=10, height_px=50.0, shift=0.0):
    """GT frames with ``per_class`` road beacons and barriers each (no two boxes overlap);
    ``shift`` in (0, 1) moves every box by that fraction of the spacing (a second, disjoint set)."""
    gts = []
    for _ in range(n_frames):
        n = 2 * per_class
        x = (np.arange(n) + shift) * 4.0 - 40
        loc = np.column_stack([x, np.full(n, 1.6), rng.uniform(8, 30, n)])
        dims = np.tile([0.4, 1.0, 0.4], (n, 1))
        dims[per_class:] = [1.6, 1.0, 0.4]            # barriers: l h w
        x1 = (np.arange(n) + shift) * 60.0
        bbox = np.column_stack([x1, np.full(n, 150.0), x1 + 40, 150.0 + np.full(n, height_px)])
        gts.append(dict(name=np.array(['road_beacon'] * per_class + ['barrier'] * per_class),
                        truncated=np.zeros(n), occluded=np.zeros(n, dtype=np.int64),
                        alpha=rng.uniform(-3, 3, n), bbox=bbox, dimensions=dims, location=loc,
                        rotation_y=rng.uniform(-3, 3, n)))
    return gts


def _as_predictions(gts, rng, keep=None):
    dts = []
    for gt in gts:
        idx = np.arange(len(gt['name'])) if keep is None else keep(gt)
        dt = {k: np.asarray(v)[idx] for k, v in gt.items()}
        dt['score'] = rng.uniform(0.1, 1.0, len(idx))
        dts.append(dt)
    return dts


def test_rzdg_perfect_predictions_score_100_everywhere():
    rng = np.random.default_rng(3)
    gts = _crafted(rng)
    table, ret = kitti_eval_cpu(gts, _as_predictions(gts, rng), ['road_beacon', 'barrier'])
    assert 'road_beacon' in table
    for cls in ('road_beacon', 'barrier', 'mAP'):
        for kind in ('3D', 'BEV', '2D', 'AOS'):
            for n_pts in (11, 40):
                for diff in ('easy', 'moderate', 'hard'):
                    assert np.isclose(ret[f'RZDG/{cls}_{kind}_AP{n_pts}_{diff}'], 100.0)


def test_rzdg_half_the_beacons_missing():
    # 50 beacons, 25 found with precision 1: recall 0.5. The 40-point AP samples recall
    # 1/40 .. 40/40, 20 of them <= 0.5 -> 50 %; the 11-point AP samples 0, 0.1, .., 1.0,
    # 6 of them <= 0.5 -> 6/11. Barriers all found -> 100; the mean is over both classes.
    rng = np.random.default_rng(4)
    gts = _crafted(rng)
    dts = _as_predictions(gts, rng, keep=lambda gt: np.r_[np.arange(5), np.arange(10, 20)])
    _, ret = kitti_eval_cpu(gts, dts, ['road_beacon', 'barrier'])
    for kind in ('3D', 'BEV', '2D'):
        assert np.isclose(ret[f'RZDG/road_beacon_{kind}_AP40_moderate'], 50.0)
        assert np.isclose(ret[f'RZDG/road_beacon_{kind}_AP11_moderate'], 600 / 11)
        assert np.isclose(ret[f'RZDG/barrier_{kind}_AP40_hard'], 100.0)
        assert np.isclose(ret[f'RZDG/mAP_{kind}_AP40_easy'], 75.0)


def test_rzdg_difficulty_levels_height_and_iou_threshold():
    rng = np.random.default_rng(5)
    big = _crafted(rng, height_px=50.0)          # easy, moderate and hard
    small = _crafted(rng, height_px=30.0, shift=0.5)   # moderate and hard only
    gts = [{k: np.concatenate([b[k], s[k]]) for k in b} for b, s in zip(big, small)]
    n = len(big[0]['name'])
    dts = _as_predictions(gts, rng, keep=lambda gt: np.arange(n))   # the big ones only
    _, ret = kitti_eval_cpu(gts, dts, ['road_beacon', 'barrier'], eval_types=['bbox', '3d'])
    assert np.isclose(ret['RZDG/road_beacon_3D_AP40_easy'], 100.0)
    assert np.isclose(ret['RZDG/road_beacon_3D_AP40_moderate'], 50.0)
    assert np.isclose(ret['RZDG/barrier_2D_AP40_hard'], 50.0)
    assert not any('BEV' in key for key in ret)

    # raised by 0.3 m: BEV IoU 1, 3D IoU 0.7/1.3 > 0.5 -> found; raised by 0.4 m: 0.6/1.4 < 0.5
    for lift, ap3d in ((0.3, 100.0), (0.4, 0.0)):
        dts = _as_predictions(big, rng)
        for dt in dts:
            dt['location'] = dt['location'] - [0, lift, 0]
        _, ret = kitti_eval_cpu(big, dts, ['road_beacon', 'barrier'])
        assert np.isclose(ret['RZDG/mAP_BEV_AP40_moderate'], 100.0)
        assert np.isclose(ret['RZDG/mAP_3D_AP40_moderate'], ap3d)
    _, ret = kitti_eval_cpu(big, dts, ['road_beacon'], RZDG_PROTOCOL.with_min_overlap(0.25))
    assert np.isclose(ret['RZDG/road_beacon_3D_AP40_moderate'], 100.0)

    swapped = _as_predictions(big, rng)          # right boxes, wrong class names
    for dt in swapped:
        dt['name'] = np.where(dt['name'] == 'barrier', 'road_beacon', 'barrier')
    _, ret = kitti_eval_cpu(big, swapped, ['Road beacon', 'Barrier'])
    assert ret['RZDG/mAP_3D_AP40_moderate'] == 0.0
    with pytest.raises(ValueError, match='no class'):
        kitti_eval_cpu(big, swapped, ['Car'])


# ---------------------------------------------------------------- RZDGKittiMetric
def _rzdg_scene(n_frames=10):
    """Infos of frames with 5 beacons and 5 barriers each, GT 2D boxes by projection."""
    rng = np.random.default_rng(6)
    infos, cam_boxes = [], []
    for f in range(n_frames):
        x = np.r_[np.linspace(-4, 4, 5), np.linspace(-3, 5, 5)]
        z = np.r_[np.full(5, 7.0), np.full(5, 11.0)]
        hwl = np.r_[np.tile([1.0, 0.4, 0.4], (5, 1)), np.tile([1.0, 0.4, 1.5], (5, 1))]
        boxes = np.column_stack([x, np.full(10, 1.6), z, hwl, rng.uniform(-0.3, 0.3, 10)])
        corners = AXES.lidar_to_rect(lidar_box_corners(cam_boxes_to_lidar(boxes, AXES))
                                     .reshape(-1, 3))
        uv = AXES.project_rect(corners).reshape(10, 8, 2)
        bbox = np.column_stack([uv.min(1), uv.max(1)])
        instances = [dict(bbox=bbox[i].tolist(), bbox_label=int(i >= 5),
                          bbox_3d=boxes[i, [0, 1, 2, 5, 3, 4, 6]].tolist(), truncated=0.0,
                          occluded=0, alpha=float(boxes[i, 6] - np.arctan2(x[i], z[i])))
                     for i in range(10)]
        infos.append(dict(sample_idx=f, instances=instances, images={'CAM0': dict(
            img_path=f'training/image_0/{100 + f:06d}.png', height=375, width=1242,
            cam2img=to_homogeneous(AXES.P0).tolist(),
            lidar2cam=AXES.lidar_to_cam_rect.tolist())}))
        cam_boxes.append(boxes)
    pkl = dict(metainfo=dict(categories={'road_beacon': 0, 'barrier': 1}), data_list=infos)
    return pkl, cam_boxes


@pytest.mark.parametrize('frame', ['lidar', 'camera'])
def test_rzdg_metric_on_fake_data_samples(tmp_path, frame):
    import mmengine
    from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes
    pkl, cam_boxes = _rzdg_scene()
    mmengine.dump(pkl, tmp_path / 'infos.pkl')
    from mmdet3d.registry import METRICS
    metric = METRICS.build(dict(type='RZDGKittiMetric', ann_file=str(tmp_path / 'infos.pkl'),
                                metric='bbox', pred_dir=str(tmp_path / 'pred')))
    metric.dataset_meta = dict(classes=('road_beacon', 'barrier'))
    rng = np.random.default_rng(7)
    samples = []
    for idx, boxes in enumerate(cam_boxes):
        if frame == 'lidar':
            pred = LiDARInstance3DBoxes(torch.tensor(cam_boxes_to_lidar(boxes, AXES),
                                                     dtype=torch.float32))
        else:   # SMOKE-style: camera boxes x y z l h w ry
            pred = CameraInstance3DBoxes(torch.tensor(boxes[:, [0, 1, 2, 5, 3, 4, 6]],
                                                      dtype=torch.float32))
        samples.append(_data_sample(idx, pred, [0] * 5 + [1] * 5, rng.uniform(0.2, 1, 10)))
    metric.process([{}] * len(samples), samples)
    ret = metric.compute_metrics(metric.results)
    for key in ('RZDG/road_beacon_3D_AP40_moderate', 'RZDG/barrier_BEV_AP40_moderate',
                'RZDG/mAP_3D_AP40_moderate', 'RZDG/mAP_2D_AP11_easy', 'RZDG/mAP_3D_AP40_hard'):
        assert np.isclose(ret[key], 100.0, atol=1e-3), (key, ret[key])
    assert ret['RZDG/mAP_AOS_AP40_moderate'] > 99.9

    files = sorted((tmp_path / 'pred').glob('*.txt'))
    assert [p.name for p in files] == [f'{100 + f:06d}.txt' for f in range(len(cam_boxes))]
    objects = read_label(files[3], with_score=True)
    assert [o.cls for o in objects].count('barrier') == 5
    got = sorted((tuple(np.round(o.box_cam[[0, 2, 3, 4, 5]], 3)) for o in objects))
    want = sorted(tuple(np.round(b[[0, 2, 3, 4, 5]], 3)) for b in cam_boxes[3])
    np.testing.assert_allclose(got, want, atol=2e-3)

    only_files = RZDGKittiMetric(str(tmp_path / 'infos.pkl'), format_only=True,
                                 pred_dir=str(tmp_path / 'pred_only'))
    only_files.dataset_meta = metric.dataset_meta
    only_files.process([{}] * len(samples), samples)
    assert only_files.compute_metrics(only_files.results) == {}
    assert (tmp_path / 'pred_only' / files[3].name).read_text() == files[3].read_text()
