"""``RZDGDataset``: RZDG info files (tools/create_data.py) for mmdet3d detectors."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from mmdet3d.datasets import KittiDataset
from mmdet3d.datasets.det3d_dataset import Det3DDataset
from mmdet3d.registry import DATASETS
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes, LiDARInstance3DBoxes

from rzdg.datasets.infos import CAM_KEY
from rzdg.format import CLASSES, RZDGFormatError
from rzdg.utils.safe_pickle import UnsafePickleError


@DATASETS.register_module()
class RZDGDataset(KittiDataset):
    """KITTI-layout roadwork-zone dataset with one camera (``CAM0``).

    Serves LiDAR-only (PointPillars, ``box_type_3d='LiDAR'``), camera-only mono3d (SMOKE,
    ``box_type_3d='Camera'``, ``load_type='fov_image_based'``) and fusion (MVXNet) pipelines.
    """

    METAINFO = {
        'classes': CLASSES,
        # the real objects are red/white; beacon orange-red, barrier deep red
        'palette': [(255, 80, 0), (200, 0, 40)],
    }

    def __init__(self, *args, default_cam_key: str = CAM_KEY,
                 pcd_limit_range=(0, -40, -3, 80, 40, 3), **kwargs):
        super().__init__(*args, default_cam_key=default_cam_key,
                         pcd_limit_range=list(pcd_limit_range), **kwargs)

    def load_data_list(self) -> list:
        """mmengine's loading (through the restricted info unpickler of :mod:`rzdg.compat`),
        with the info file named on a refused object and an empty split named as its
        ``ImageSets`` file."""
        try:
            data_list = super().load_data_list()
        except UnsafePickleError as err:
            raise UnsafePickleError(f'{self.ann_file}: {err}') from None
        if not data_list:
            split = self.metainfo.get('split', Path(self.ann_file).stem.split('_')[-1])
            raise RZDGFormatError(Path(self.data_root or '') / 'ImageSets' / f'{split}.txt',
                                  f'empty split: {self.ann_file} holds no frames')
        return data_list

    def parse_ann_info(self, info: dict) -> dict:
        """As KittiDataset, but with this dataset's camera (not KITTI's ``CAM2``) and the exact
        LiDAR boxes of the info file."""
        ann_info = Det3DDataset.parse_ann_info(self, info)
        if ann_info is None:
            ann_info = {'gt_bboxes_3d': np.zeros((0, 7), dtype=np.float32),
                        'gt_labels_3d': np.zeros(0, dtype=np.int64)}
            if self.load_type in ('fov_image_based', 'mv_image_based'):
                ann_info.update(gt_bboxes=np.zeros((0, 4), dtype=np.float32),
                                gt_bboxes_labels=np.zeros(0, dtype=np.int64),
                                centers_2d=np.zeros((0, 2), dtype=np.float32),
                                depths=np.zeros(0, dtype=np.float32))
        ann_info = self._remove_dontcare(ann_info)
        if self.box_mode_3d == Box3DMode.LIDAR and 'bbox_3d_lidar' in ann_info:
            # exact conversion (tools/create_data.py via rzdg.structures.frames); mmdet3d's
            # camera->LiDAR yaw (-ry - pi/2) ignores any camera yaw relative to the LiDAR
            ann_info['gt_bboxes_3d'] = LiDARInstance3DBoxes(
                ann_info.pop('bbox_3d_lidar').astype(np.float32).reshape(-1, 7))
            return ann_info
        lidar2cam = np.array(info['images'][self.default_cam_key]['lidar2cam'])
        ann_info['gt_bboxes_3d'] = CameraInstance3DBoxes(ann_info['gt_bboxes_3d']).convert_to(
            self.box_mode_3d, np.linalg.inv(lidar2cam))
        return ann_info
