"""``RZDGKittiMetric``: mmdet3d's KittiMetric with the CPU evaluation and RZDG's class table.

Prediction handling (LiDAR or camera boxes, 2D clipping, alpha) is mmdet3d's ``KittiMetric``;
what changes: the boxes kept are :func:`rzdg.evaluation.valid_boxes.valid_boxes`' (the set
``RZDGGeoMetric`` geo-localizes), GT names come from the info file's own ``categories``, AP
comes from :func:`rzdg.evaluation.kitti_cpu.kitti_eval_cpu` (no GPU), and per-frame 16-column
prediction files (docs/dataset_format.md) are written atomically to ``pred_dir`` for
``tools/geoloc.py``.
"""
from __future__ import annotations

import os.path as osp
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Union

import numpy as np

from mmengine.logging import MMLogger, print_log

from mmdet3d.evaluation.metrics import KittiMetric
from mmdet3d.registry import METRICS

from rzdg.evaluation.kitti_cpu import DONT_CARE, get_protocol, kitti_eval_cpu
from rzdg.format.predictions import result_object, write_prediction_files
from rzdg.evaluation.valid_boxes import EVAL_RANGE, evaluation_camera, valid_boxes
from rzdg.format.boxes import camera_dims_to_label
from rzdg.structures.frames import wrap_angle_rad
from rzdg.utils.safe_pickle import load_info


def _empty_kitti_annos() -> dict:
    return {'name': np.array([]), 'truncated': np.array([]), 'occluded': np.array([]),
            'alpha': np.array([]), 'bbox': np.zeros([0, 4]), 'dimensions': np.zeros([0, 3]),
            'location': np.zeros([0, 3]), 'rotation_y': np.array([]), 'score': np.array([])}


def instances_to_kitti_annos(instances: Sequence[dict], label2cat: dict, where: str) -> dict:
    """mmdet3d info ``instances`` (camera boxes ``x y z l h w ry``, bottom centre) -> one KITTI
    anno dict; label -1 -> 'DontCare'. ``where`` names the sample in error messages."""
    if len(instances) == 0:
        return _empty_kitti_annos()
    cols = {k: [] for k in _empty_kitti_annos()}
    for n, inst in enumerate(instances):
        missing = [k for k in ('bbox_label', 'bbox', 'bbox_3d', 'truncated', 'occluded', 'alpha')
                   if k not in inst]
        if missing:
            raise ValueError(f'{where}, instance {n}: missing {missing}')
        label = int(inst['bbox_label'])
        if label != -1 and label not in label2cat:
            raise ValueError(f'{where}, instance {n}: label {label} not in categories '
                             f'{label2cat}')
        box3d = np.asarray(inst['bbox_3d'], dtype=np.float64)
        cols['name'].append(DONT_CARE if label == -1 else label2cat[label])
        cols['truncated'].append(float(inst['truncated']))
        cols['occluded'].append(int(inst['occluded']))
        cols['alpha'].append(float(inst['alpha']))
        cols['bbox'].append(np.asarray(inst['bbox'], dtype=np.float64))
        cols['location'].append(box3d[:3])
        cols['dimensions'].append(box3d[3:6])
        cols['rotation_y'].append(box3d[6])
        cols['score'].append(float(inst.get('score', 0.0)))
    return {k: np.array(v) for k, v in cols.items()}


@METRICS.register_module()
class RZDGKittiMetric(KittiMetric):
    """KITTI AP3D / APBEV / AP2D / AOS (11 and 40 points, easy / moderate / hard) on CPU.

    Args (beyond mmdet3d's ``KittiMetric``):
        data_root: folder a relative ``ann_file`` is under (as for the datasets).
        pred_dir: folder for per-frame prediction files ``<frame>.txt`` (16 columns, KITTI label
            + score, as ``tools/geoloc.py --pred`` reads); ``submission_prefix`` is an alias.
        protocol: 'rzdg' (road_beacon, barrier at IoU 0.5; keys ``RZDG/...``) or 'kitti'
            (mmdet3d's KITTI table; keys ``KITTI/...``), or a ``KittiProtocol``.
        min_overlap: if set, one IoU threshold for 2D, BEV and 3D instead of the protocol's.
        default_cam_key: camera of ``info['images']`` to project with; None picks the only
            camera with ``cam2img``, else 'CAM2'.
        ``pcd_limit_range`` and ``default_cam_key`` define the evaluated view; give
        ``RZDGGeoMetric`` the same ones.
    Keys of the 3D head have no head prefix (``RZDG/road_beacon_3D_AP40_moderate``,
    ``RZDG/mAP_3D_AP40_moderate``); other heads are prefixed (``pred_instances/RZDG/...``).
    """

    def __init__(self,
                 ann_file: str,
                 metric: Union[str, List[str]] = 'bbox',
                 pcd_limit_range: Sequence[float] = EVAL_RANGE,
                 prefix: Optional[str] = None,
                 pklfile_prefix: Optional[str] = None,
                 default_cam_key: Optional[str] = None,
                 format_only: bool = False,
                 submission_prefix: Optional[str] = None,
                 pred_dir: Optional[str] = None,
                 protocol='rzdg',
                 min_overlap: Optional[float] = None,
                 data_root: str = '',
                 collect_device: str = 'cpu',
                 backend_args: Optional[dict] = None) -> None:
        ann_file = osp.join(data_root, ann_file)   # an absolute ann_file stays as it is
        if pred_dir and submission_prefix and Path(pred_dir) != Path(submission_prefix):
            raise ValueError(f'pred_dir={pred_dir!r} and submission_prefix='
                             f'{submission_prefix!r} disagree; give one')
        pred_dir = pred_dir or submission_prefix
        if format_only and not pred_dir:
            raise ValueError('format_only=True needs pred_dir: the predictions would be lost')
        super().__init__(ann_file, metric=metric, pcd_limit_range=list(pcd_limit_range),
                         prefix=prefix, pklfile_prefix=pklfile_prefix,
                         default_cam_key=default_cam_key or 'CAM2', format_only=False,
                         submission_prefix=None, collect_device=collect_device,
                         backend_args=backend_args)
        # KittiMetric's own files are not written (pred_dir replaces them), so its check that
        # format_only comes with a submission_prefix is done above for pred_dir instead
        self.format_only = format_only
        self.prefix = prefix   # KittiMetric forces 'Kitti metric'; keys start with the protocol
        self.pred_dir = pred_dir
        self.cam_key_arg = default_cam_key
        self.protocol = get_protocol(protocol)
        if min_overlap is not None:
            self.protocol = self.protocol.with_min_overlap(float(min_overlap))

    # ------------------------------------------------------------ annotations
    def convert_annos_to_kitti_annos(self, data_infos: dict) -> List[dict]:
        """Add ``kitti_annos`` to every info of the loaded ann_file; names from its metainfo."""
        data_list = data_infos['data_list']
        if self.format_only:
            return data_list
        cat2label = (data_infos.get('metainfo') or {}).get('categories')
        label2cat = ({int(v): k for k, v in cat2label.items()} if cat2label
                     else dict(enumerate(self.classes)))
        for i, info in enumerate(data_list):
            info['kitti_annos'] = instances_to_kitti_annos(
                info.get('instances', []), label2cat, f'{self.ann_file}: data_list[{i}]')
        return data_list

    def _resolve_cam_key(self):
        self.default_cam_key = evaluation_camera(self.data_infos, self.cam_key_arg,
                                                 self.ann_file)

    def convert_valid_bboxes(self, box_dict: dict, info: dict) -> dict:
        """The frame's boxes in the evaluated view (:func:`valid_boxes`), as KittiMetric's."""
        return valid_boxes(box_dict, info, self.default_cam_key, self.pcd_limit_range)

    # ------------------------------------------------------------ evaluation
    def compute_metrics(self, results: List[dict]) -> Dict[str, float]:
        """Convert predictions to KITTI annos, write ``pred_dir`` files, evaluate on CPU."""
        logger: MMLogger = MMLogger.get_current_instance()
        self.classes = list(self.dataset_meta['classes'])
        if not self.format_only:
            for name in self.classes:
                self.protocol.class_index(name)   # clear error for a class it cannot score
        self.data_infos = self.convert_annos_to_kitti_annos(
            load_info(self.ann_file, backend_args=self.backend_args))
        self._resolve_cam_key()
        result_dict, tmp_dir = self.format_results(
            results, pklfile_prefix=self.pklfile_prefix, submission_prefix=None,
            classes=self.classes)
        try:
            if self.pred_dir and 'pred_instances_3d' in result_dict:
                self.write_pred_files(result_dict['pred_instances_3d'],
                                      [r['sample_idx'] for r in results])
            if self.format_only:
                logger.info(f'predictions written to {self.pred_dir}')
                return {}
            gt_annos = [self.data_infos[r['sample_idx']]['kitti_annos'] for r in results]
            metric_dict = {}
            for metric in self.metrics:
                metric_dict.update(self.kitti_evaluate(result_dict, gt_annos, metric=metric,
                                                       classes=self.classes, logger=logger))
            return metric_dict
        finally:
            if tmp_dir is not None:
                tmp_dir.cleanup()

    def kitti_evaluate(self, results_dict: dict, gt_annos: List[dict],
                       metric: Optional[str] = None, classes: Optional[List[str]] = None,
                       logger: Optional[MMLogger] = None) -> Dict[str, float]:
        """AP of every prediction head with :func:`kitti_eval_cpu` (2D only for 2D heads)."""
        ap_dict = {}
        for name, dt_annos in results_dict.items():
            if name == 'pred_instances' or metric == 'img_bbox':
                eval_types = ['bbox']
            else:
                eval_types = ['bbox', 'bev', '3d']
            table, aps = kitti_eval_cpu(gt_annos, dt_annos, classes, protocol=self.protocol,
                                        eval_types=eval_types)
            head = '' if name == 'pred_instances_3d' else f'{name}/'
            ap_dict.update({head + key: value for key, value in aps.items()})
            print_log(f'Results of {name} ({self.protocol.name}, CPU):\n{table}', logger=logger)
        return ap_dict

    # ------------------------------------------------------------ prediction files
    def frame_id(self, info: dict) -> str:
        """File stem of a frame: info['frame_id'], else its image / LiDAR file stem, else the
        zero-padded sample_idx."""
        if info.get('frame_id') is not None:
            return str(info['frame_id'])
        cam = (info.get('images') or {}).get(self.default_cam_key) or {}
        for path in (cam.get('img_path'), (info.get('lidar_points') or {}).get('lidar_path')):
            if path:
                return Path(path).stem
        return f'{int(info["sample_idx"]):06d}'

    def write_pred_files(self, det_annos: List[dict], sample_idx_list: List[int]) -> None:
        """One ``<frame>.txt`` per evaluated frame (empty if no prediction), atomically."""
        frames = {}
        for anno, sample_idx in zip(det_annos, sample_idx_list):
            objects = []
            for i in range(len(anno['score'])):
                name = anno['name'][i]
                try:
                    name = self.protocol.classes[self.protocol.class_index(name)].name
                except ValueError:
                    pass   # a class the protocol does not score keeps the dataset's spelling
                objects.append(result_object(
                    name, anno['location'][i], camera_dims_to_label(anno['dimensions'][i]),
                    anno['rotation_y'][i],
                    anno['score'][i], alpha=float(wrap_angle_rad(anno['alpha'][i])),
                    bbox2d=anno['bbox'][i]))
            frames[self.frame_id(self.data_infos[sample_idx])] = objects
        write_prediction_files(self.pred_dir, frames)
