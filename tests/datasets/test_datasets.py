"""RZDG readers, tools/create_data.py infos and the mmdet3d / mmseg datasets on a tiny fixture."""
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest

import rzdg.format as R
from rzdg.structures import frames as F


def test_readers_and_class_mapping(sim_root):
    root = R.RZDGRoot(sim_root)
    train = root.split('train')
    assert len(train) == 2 and len(root.split('val')) == 2
    for frame_id in train:
        labels = root.labels(frame_id)
        assert labels and {o.cls for o in labels} <= {'road_beacon', 'barrier'}
        assert root.lidar(frame_id).dtype == np.float32 and root.lidar(frame_id).shape[1] == 4
        assert root.image_size(frame_id) == root.image(frame_id).shape[:2]
        assert root.scene_of(frame_id) is not None
        ids = root.track_ids(frame_id, len(labels))
        assert ids is not None and len(ids) == len(labels)
    for name, want in [('Road beacon', 'road_beacon'), ('ROAD_BEACON', 'road_beacon'),
                       ('Barrier', 'barrier'), ('barrier', 'barrier'), ('DontCare', 'DontCare')]:
        assert R.normalize_class(name) == want
    with pytest.raises(R.RZDGFormatError, match='unknown class'):
        R.normalize_class('Car')


def test_boxes_project_into_2d_boxes_and_contain_points(sim_root):
    root = R.RZDGRoot(sim_root)
    checked = 0
    for frame_id in root.split('train'):
        calib, points = root.calib(frame_id), root.lidar(frame_id)
        labels = root.labels(frame_id)
        boxes = F.cam_boxes_to_lidar(np.stack([o.box_cam for o in labels]), calib)
        inside = F.points_in_lidar_boxes(points, boxes, margin_m=0.05)
        for obj, box, mask in zip(labels, boxes, inside.T):
            corners = F.lidar_box_corners(box[None])[0]
            uv = calib.project_rect(calib.lidar_to_rect(corners))
            centre_uv = uv.mean(0)
            x1, y1, x2, y2 = obj.bbox2d
            if obj.truncated == 0:
                assert x1 - 2 <= centre_uv[0] <= x2 + 2 and y1 - 2 <= centre_uv[1] <= y2 + 2
            checked += int(mask.any())
    assert checked > 0   # some boxes hold LiDAR points


def test_info_files_round_trip(sim_root):
    with open(sim_root / 'rzdg_infos_train.pkl', 'rb') as f:
        infos = pickle.load(f)
    assert infos['metainfo']['categories'] == {'road_beacon': 0, 'barrier': 1}
    root = R.RZDGRoot(sim_root)
    for info in infos['data_list']:
        frame_id = info['frame_id']
        labels = root.labels(frame_id)
        assert len(info['instances']) == len(labels)
        calib = root.calib(frame_id)
        for inst, obj in zip(info['instances'], labels):
            # camera box in mmdet3d order x y z l h w ry; LiDAR box x y z l w h yaw
            h, w, l = obj.dims_hwl
            assert np.allclose(inst['bbox_3d'], [*obj.location_rect, l, h, w, obj.rotation_y])
            assert np.allclose(inst['bbox_3d_lidar'],
                               F.cam_boxes_to_lidar(obj.box_cam[None], calib)[0])
            assert inst['bbox_label_3d'] == R.CLASSES.index(obj.cls)
            assert inst['difficulty'] == R.kitti_difficulty(obj)
        assert np.allclose(info['images']['CAM0']['lidar2cam'], calib.lidar_to_cam_rect)
        assert np.allclose(info['ego_pose'], root.pose(frame_id).as_array())
        assert (sim_root / info['lidar_points']['lidar_path']).is_file()
    with open(sim_root / 'rzdg_dbinfos_train.pkl', 'rb') as f:
        db = pickle.load(f)
    entry = db['road_beacon'][0]
    pts = np.fromfile(sim_root / entry['path'], dtype=np.float32).reshape(-1, 4)
    assert len(pts) == entry['num_points_in_gt']


# ---------------------------------------------------------------- bad input
def _copy(sim_root, tmp_path):
    dst = tmp_path / 'root'
    shutil.copytree(sim_root, dst)
    return dst


def _first(root, kind):
    return sorted((root / 'training' / kind).iterdir())[0]


@pytest.mark.parametrize('kind, corrupt, message', [
    ('label_0', lambda t: t.replace('\n', ' 0.5 0.5\n', 1), 'columns'),
    ('label_0', lambda t: t.split(' ', 1)[0] + ' x' + t.split(' ', 1)[1][1:], 'non-numeric'),
    ('label_0', lambda t: t.replace(t.split()[0], 'Truck', 1), 'unknown class'),
    ('label_0', lambda t: t.split('\n', 1)[0].rsplit(' ', 1)[0] + ' nan\n', 'NaN'),
    ('calib', lambda t: t.replace('P0:', 'P9:'), 'missing calibration key P0'),
    ('oxts', lambda t: t.rsplit(' ', 1)[0] + '\n', '5 numbers'),
])
def test_malformed_text_names_file_and_line(sim_root, tmp_path, kind, corrupt, message):
    root_dir = _copy(sim_root, tmp_path)
    path = _first(root_dir, kind)
    path.write_text(corrupt(path.read_text()))
    reader = {'label_0': R.read_label, 'calib': R.read_calib, 'oxts': R.read_pose}[kind]
    with pytest.raises(R.RZDGFormatError, match=message) as err:
        reader(path)
    assert str(path) in str(err.value)
    if kind != 'calib':
        assert f'{path}:1' in str(err.value)


def test_truncated_lidar_and_missing_file(sim_root, tmp_path):
    root_dir = _copy(sim_root, tmp_path)
    path = _first(root_dir, 'lidar')
    path.write_bytes(path.read_bytes()[:-6])
    with pytest.raises(R.RZDGFormatError, match='truncated') as err:
        R.read_lidar(path)
    assert str(path) in str(err.value)
    with pytest.raises(R.RZDGFormatError, match='missing file'):
        R.read_calib(root_dir / 'training' / 'calib' / '999999.txt')


@pytest.mark.parametrize('workers', [1, 2])
def test_create_data_fails_cleanly_on_bad_input(sim_root, tmp_path, capsys, workers):
    from cli_lib import run_tool
    root_dir = _copy(sim_root, tmp_path)
    for pkl in root_dir.glob('rzdg_infos_*.pkl'):
        pkl.unlink()
    frame = R.read_imageset(root_dir / 'ImageSets' / 'val.txt')[0]
    label = root_dir / 'training' / 'label_0' / f'{frame}.txt'
    label.write_text('Truck 0 0 0 0 0 1 1 1 1 1 1 1 1 0\n')
    assert run_tool('create_data', ['--root', root_dir, '--workers', workers]) == 1
    err = capsys.readouterr().err
    assert f'{label}:1' in err and 'unknown class' in err
    assert (root_dir / 'rzdg_infos_train.pkl').is_file()        # done before the bad split
    assert not (root_dir / 'rzdg_infos_val.pkl').exists()       # nothing half-written
    assert not list(root_dir.glob('.rzdg_infos_val.pkl.*'))


# ---------------------------------------------------------------- OpenMMLab datasets
def _det3d_dataset(sim_root, pipeline, **kwargs):
    from mmdet3d.registry import DATASETS
    from mmengine.registry import DefaultScope
    import rzdg.openmmlab  # noqa: F401
    with DefaultScope.overwrite_default_scope('mmdet3d'):
        return DATASETS.build(dict(type='RZDGDataset', data_root=str(sim_root),
                                   ann_file='rzdg_infos_train.pkl',
                                   data_prefix=dict(pts='', img=''), pipeline=pipeline,
                                   **kwargs))


def test_rzdg_dataset_with_mmdet3d_lidar_pipeline(sim_root):
    db_sampler = dict(
        data_root=str(sim_root) + '/', info_path=str(sim_root / 'rzdg_dbinfos_train.pkl'),
        rate=1.0, classes=['road_beacon', 'barrier'],
        prepare=dict(filter_by_difficulty=[], filter_by_min_points=dict(road_beacon=1,
                                                                        barrier=1)),
        sample_groups=dict(road_beacon=2, barrier=2),
        points_loader=dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=4, use_dim=4))
    pipeline = [
        dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=4, use_dim=4),
        dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True),
        dict(type='ObjectSample', db_sampler=db_sampler),
        dict(type='Pack3DDetInputs', keys=['points', 'gt_bboxes_3d', 'gt_labels_3d'])]
    dataset = _det3d_dataset(sim_root, pipeline)
    assert len(dataset) == 2 and dataset.metainfo['classes'] == ('road_beacon', 'barrier')
    info = dataset.get_data_info(0)
    assert info['lidar_points']['lidar_path'].startswith(str(sim_root))
    sample = dataset[0]['data_samples']
    boxes = sample.gt_instances_3d.bboxes_3d
    n_labels = len(info['instances'])
    assert len(boxes) >= n_labels   # original boxes plus the sampled ones
    got = boxes.tensor[:n_labels].numpy()
    want = np.array([i['bbox_3d_lidar'] for i in info['instances']])
    assert np.allclose(got, want, atol=1e-4)


def test_rzdg_dataset_mono3d_pipeline(sim_root):
    pipeline = [
        dict(type='LoadImageFromFileMono3D'),
        dict(type='LoadAnnotations3D', with_bbox=True, with_label=True, with_bbox_3d=True,
             with_label_3d=True, with_bbox_depth=True),
        dict(type='Pack3DDetInputs', keys=['img', 'gt_bboxes', 'gt_bboxes_labels',
                                           'gt_bboxes_3d', 'gt_labels_3d', 'centers_2d',
                                           'depths'])]
    dataset = _det3d_dataset(sim_root, pipeline, load_type='fov_image_based',
                             box_type_3d='Camera', modality=dict(use_lidar=False,
                                                                 use_camera=True))
    sample = dataset[0]
    assert sample['inputs']['img'].shape[0] == 3
    gt = sample['data_samples'].gt_instances_3d
    info = dataset.get_data_info(0)
    cam = info['cam_instances']['CAM0'] if 'cam_instances' in info else info['instances']
    assert np.allclose(gt.bboxes_3d.tensor.numpy(), [i['bbox_3d'] for i in cam], atol=1e-4)


def test_rzdg_seg_dataset_with_mmseg_pipeline(sim_root):
    from mmengine.registry import DefaultScope
    from mmseg.registry import DATASETS
    import rzdg.openmmlab  # noqa: F401
    with DefaultScope.overwrite_default_scope('mmseg'):
        dataset = DATASETS.build(dict(
            type='RZDGSegDataset', data_root=str(sim_root), ann_file='ImageSets/seg_train.txt',
            data_prefix=dict(img_path='training/image_0', seg_map_path='training/mask_0'),
            pipeline=[dict(type='LoadImageFromFile'), dict(type='LoadAnnotations'),
                      dict(type='PackSegInputs')]))
    assert len(dataset) == 2
    sample = dataset[0]
    seg = sample['data_samples'].gt_sem_seg.data.numpy()
    frame_id = R.read_imageset(sim_root / 'ImageSets' / 'seg_train.txt')[0]
    assert np.array_equal(seg[0], R.read_mask(sim_root / 'training' / 'mask_0' / f'{frame_id}.png'))
    assert set(np.unique(seg)) <= {0, 1, 2, 255}


def test_seg_dataset_frame_stride_keeps_every_nth_frame(sim_root):
    """The CPU recipes validate during training on every 4th val frame: the stride must keep
    frames 0, n, 2n ... of the ImageSets list, in order, and reject a stride below 1."""
    from mmengine.registry import DefaultScope
    from mmseg.registry import DATASETS
    import rzdg.openmmlab  # noqa: F401
    cfg = dict(type='RZDGSegDataset', data_root=str(sim_root), ann_file='ImageSets/seg_train.txt',
               data_prefix=dict(img_path='training/image_0', seg_map_path='training/mask_0'),
               pipeline=[])
    frame_ids = R.read_imageset(sim_root / 'ImageSets' / 'seg_train.txt')
    with DefaultScope.overwrite_default_scope('mmseg'):
        strided = DATASETS.build(dict(cfg, frame_stride=2))
        with pytest.raises(ValueError, match='frame_stride'):
            DATASETS.build(dict(cfg, frame_stride=0))
    kept = [Path(info['img_path']).stem for info in strided.load_data_list()]
    assert kept == frame_ids[::2] and len(strided) == len(frame_ids[::2])
