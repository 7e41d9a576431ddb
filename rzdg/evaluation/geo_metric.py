"""``RZDGGeoMetric``: geo-localization precision / recall / F1 of a 3D detector's predictions.

Placed next to ``RZDGKittiMetric`` in a config's evaluator list, one ``tools/test.py`` run logs
both tables: the split's predictions go, in memory, through the tracker, tracklet fusion and
local->global transform of :mod:`rzdg.geo` against the surveyed positions. The boxes are those
``RZDGKittiMetric`` scores and writes to its prediction files (:mod:`rzdg.evaluation.valid_boxes`,
the detector's evaluated view), so ``tools/geoloc.py --pred`` on the files gives these numbers.
A split without geo ground truth is skipped with a log line. The metric writes nothing: it keeps
its last run (``last_run``, a :class:`~rzdg.geo.run.GeoResult`), which ``GeoOutputHook`` writes.
"""
from __future__ import annotations

import os.path as osp
from typing import Optional, Sequence

from mmdet3d.registry import METRICS
from mmengine.evaluator import BaseMetric
from mmengine.logging import MMLogger

from rzdg.format import RZDGRoot
from rzdg.format.predictions import result_object
from rzdg.format.boxes import camera_box_to_label
from rzdg.evaluation.valid_boxes import EVAL_RANGE, evaluation_camera, valid_boxes
from rzdg.utils.safe_pickle import load_info

GEO_KEYS = ('precision', 'recall', 'f1', 'tp', 'fp', 'fn', 'mean_error_m', 'median_error_m')


@METRICS.register_module()
class RZDGGeoMetric(BaseMetric):
    """Geo P/R/F1 at ``threshold_m`` for the split of ``ann_file`` (its metainfo ``split``;
    relative to ``data_root``); class names from the dataset's ``dataset_meta``.

    ``config`` is a geo-localization config (``configs/geoloc/*.py``; None: ``default.py``),
    ``fusion`` / ``transform`` / ``frame`` / ``tracker_cfg`` override it as in
    ``tools/geoloc.py``. ``pcd_limit_range`` / ``default_cam_key`` define the evaluated view as
    for ``RZDGKittiMetric`` (give both the same); ``score_thr`` > 0 drops more boxes than the
    prediction files do.
    """

    default_prefix = 'geo'

    def __init__(self, data_root: str, ann_file: str, config=None, fusion: Optional[str] = None,
                 transform: Optional[str] = None, frame: Optional[str] = None,
                 tracker_cfg=None, threshold_m: float = 1.0, all_gt: bool = False,
                 score_thr: float = 0.0, pcd_limit_range: Sequence[float] = EVAL_RANGE,
                 default_cam_key: Optional[str] = None, collect_device: str = 'cpu',
                 prefix: Optional[str] = None):
        super().__init__(collect_device=collect_device, prefix=prefix)
        self.data_root = data_root
        self.ann_file = osp.join(data_root, ann_file)   # an absolute ann_file stays as it is
        from rzdg.geo.config import load_geoloc_config
        # the geo config with this metric's overrides, built once
        self.geo_config = load_geoloc_config(config, fusion=fusion, transform=transform,
                                             frame=frame, tracker=tracker_cfg)
        self.threshold_m, self.all_gt, self.score_thr = threshold_m, all_gt, score_thr
        self.pcd_limit_range = tuple(pcd_limit_range)
        self.default_cam_key = default_cam_key
        self.last_run = None     # the GeoResult of the last evaluation (None: skipped / none yet)

    def process(self, data_batch, data_samples: Sequence[dict]) -> None:
        """Keep each frame's predictions (LiDAR or camera boxes, scores, labels) on the CPU."""
        for sample in data_samples:
            pred = sample['pred_instances_3d']
            self.results.append(dict(sample_idx=sample['sample_idx'], **{
                key: pred[key].detach().to('cpu').clone()
                for key in ('bboxes_3d', 'scores_3d', 'labels_3d')}))

    def compute_metrics(self, results: list) -> dict:
        from rzdg.geo.run import BoxSource, run_geoloc
        logger = MMLogger.get_current_instance()
        self.last_run = None
        infos = load_info(self.ann_file)
        split = infos['metainfo'].get('split')
        # mmengine's sample_idx is the position in the (unfiltered) test data list
        data_list = infos['data_list']
        frames = [info['frame_id'] for info in data_list]
        root = RZDGRoot(self.data_root)
        scenes = {root.scene_of(frames[r['sample_idx']]) for r in results}
        if not any(s is not None and root.geo_gt(s) is not None for s in scenes):
            logger.info(f'geo-evaluation skipped: split {split!r} of {self.data_root} has no '
                        'sequences with geo ground truth (geo_gt/<scene>.txt)')
            return {}
        detections, non_finite = self._detections(results, data_list)
        if non_finite:
            logger.warning(f'geo-evaluation: {non_finite} predicted boxes with '
                           'non-finite values dropped')
        self.last_run = run_geoloc(self.data_root, split, BoxSource.in_memory(detections),
                                   self.geo_config, threshold_m=self.threshold_m,
                                   all_gt=self.all_gt, progress=False)
        geo = self.last_run.results
        logger.info('geo-localization @%.2f m: P %.3f  R %.3f  F1 %.3f  (TP %d, FP %d, FN %d)'
                    % (self.threshold_m, geo['precision'], geo['recall'], geo['f1'],
                       geo['tp'], geo['fp'], geo['fn']))
        metrics = {k: geo[k] for k in GEO_KEYS if k in geo and geo[k] is not None}
        for cls, per in geo.get('per_class', {}).items():
            metrics.update({f'{cls}_{k}': per[k] for k in ('precision', 'recall', 'f1')
                            if per.get(k) is not None})
        return metrics

    def _detections(self, results: list, data_list: list) -> tuple[dict, int]:
        """``{frame id: [scored KITTI object]}`` of the boxes in the evaluated view (those the
        prediction files hold), and how many non-finite boxes were dropped."""
        classes = self.dataset_meta['classes']
        cam_key = evaluation_camera(data_list, self.default_cam_key, self.ann_file)
        detections, non_finite = {}, 0
        for r in results:
            info = data_list[r['sample_idx']]
            valid = valid_boxes(r, info, cam_key, self.pcd_limit_range)
            non_finite += valid['num_non_finite']
            keep = valid['scores'] >= self.score_thr
            detections[info['frame_id']] = [
                result_object(classes[int(label)], *camera_box_to_label(box), score)
                for box, score, label in zip(valid['box3d_camera'][keep],
                                             valid['scores'][keep], valid['label_preds'][keep])]
        return detections, non_finite
