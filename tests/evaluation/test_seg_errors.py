"""Segmenter error analysis: confusion and pixel accuracy by object depth on hand-counted masks."""
import numpy as np
import pytest

from rzdg.evaluation.seg_errors import SegErrors, confusion, object_depth_map
from rzdg.format.labels import LabelObject


def _obj(cls, box, depth):
    return LabelObject(cls=cls, truncated=0.0, occluded=0, alpha=0.0,
                       bbox2d=np.array(box, float), dims_hwl=np.ones(3),
                       location_rect=np.array([0.0, 1.0, depth]), rotation_y=0.0)


def test_confusion_counts_pixels_and_leaves_ignore_out():
    gt = np.array([[0, 0, 1], [2, 255, 1]])
    pred = np.array([[0, 1, 1], [0, 2, 2]])
    conf = confusion(gt, pred)
    assert conf.sum() == 5
    assert conf[0, 0] == 1 and conf[0, 1] == 1 and conf[1, 1] == 1 and conf[1, 2] == 1
    assert conf[2, 0] == 1
    with pytest.raises(ValueError, match='differ in size'):
        confusion(gt, pred[:, :2])


def test_nearer_object_claims_the_pixels_of_overlapping_boxes():
    far, near = _obj('barrier', (0, 0, 5, 3), 30.0), _obj('barrier', (3, 0, 7, 3), 8.0)
    depth = object_depth_map((4, 10), [near, far, _obj('road_beacon', (0, 0, 9, 3), 1.0)], 2)
    assert np.all(depth[:4, 0:3] == 30.0) and np.all(depth[:4, 3:8] == 8.0)
    assert np.all(np.isnan(depth[:, 8:]))   # the beacon's box is not a barrier's


def test_accuracy_by_depth_and_confusion_report():
    gt = np.zeros((10, 20), np.uint8)
    gt[1:5, 1:5] = 1                       # a beacon at 5 m: 16 pixels
    gt[6:8, 10:20] = 2                     # a barrier at 25 m: 20 pixels
    gt[0, 19] = 2                          # a barrier pixel outside every box
    pred = np.zeros_like(gt)
    pred[1:3, 1:5] = 1                     # 8 of the beacon's pixels right
    pred[6:8, 10:15] = 2                   # 10 of the barrier's right ...
    pred[6:8, 15:20] = 1                   # ... 10 read as beacon
    objects = [_obj('road_beacon', (1, 1, 4, 4), 5.0), _obj('barrier', (10, 6, 19, 7), 25.0)]
    errors = SegErrors()
    errors.add(gt, pred, objects)
    report = errors.report()
    assert report['acc_by_depth']['road_beacon'] == {'0-10 m': dict(pixels=16, acc_pct=50.0)}
    assert report['acc_by_depth']['barrier'] == {'20-30 m': dict(pixels=20, acc_pct=50.0),
                                                 'unboxed': dict(pixels=1, acc_pct=0.0)}
    barrier = report['confusion']['barrier']
    assert barrier['pixels'] == 21
    assert barrier['predicted_pct'] == {'background': round(100 / 21, 2),
                                        'road_beacon': round(1000 / 21, 2),
                                        'barrier': round(1000 / 21, 2)}
    assert report['confusion']['background']['predicted_pct']['background'] == 100.0
