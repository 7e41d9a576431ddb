"""RZDGIoUMetric: mmseg's IoUMetric plus per-class IoU / Acc from the same areas."""
import numpy as np
import pytest
import torch

import rzdg.openmmlab  # noqa: F401  (registers the metric)
from rzdg.evaluation.seg_metric import RZDGIoUMetric

CLASSES = ('background', 'road_beacon', 'barrier')


def _sample(pred, gt):
    return dict(pred_sem_seg=dict(data=torch.from_numpy(pred)[None]),
                gt_sem_seg=dict(data=torch.from_numpy(gt)[None]))


def test_per_class_values_match_a_confusion_matrix():
    rng = np.random.default_rng(0)
    metric = RZDGIoUMetric(iou_metrics=['mIoU'])
    metric.dataset_meta = dict(classes=CLASSES)
    conf = np.zeros((3, 3), np.int64)
    for _ in range(3):
        gt = rng.integers(0, 3, (20, 30))
        pred = np.where(rng.random((20, 30)) < 0.7, gt, rng.integers(0, 3, (20, 30)))
        gt[0, :5] = 255                            # ignored pixels count nowhere
        metric.process({}, [_sample(pred, gt)])
        keep = gt != 255
        conf += np.bincount(3 * gt[keep] + pred[keep], minlength=9).reshape(3, 3)
    metrics = metric.compute_metrics(metric.results)
    tp = np.diag(conf)
    iou = tp / (conf.sum(0) + conf.sum(1) - tp)
    acc = tp / conf.sum(1)
    for i, name in enumerate(CLASSES):
        assert metrics[f'IoU.{name}'] == pytest.approx(100 * iou[i], abs=0.006)
        assert metrics[f'Acc.{name}'] == pytest.approx(100 * acc[i], abs=0.006)
    assert metrics['mIoU'] == pytest.approx(100 * iou.mean(), abs=0.006)
    assert {'aAcc', 'mIoU', 'mAcc'} <= set(metrics)


def test_a_class_absent_from_prediction_and_labels_is_nan():
    metric = RZDGIoUMetric(iou_metrics=['mIoU'])
    metric.dataset_meta = dict(classes=CLASSES)
    gt = np.zeros((4, 4), np.int64)
    gt[:2] = 1
    metric.process({}, [_sample(gt.copy(), gt)])
    metrics = metric.compute_metrics(metric.results)
    assert metrics['IoU.road_beacon'] == 100.0 and np.isnan(metrics['IoU.barrier'])
