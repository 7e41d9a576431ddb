"""ObjectCentredCrop: crops over an object when asked, mmseg's RandomCrop otherwise."""
import numpy as np
import pytest

import rzdg.openmmlab  # noqa: F401  (registers the transforms)
from mmengine.registry import DefaultScope
from mmseg.registry import TRANSFORMS


def _build(cfg):
    with DefaultScope.overwrite_default_scope('mmseg'):
        return TRANSFORMS.build(cfg)


def _frame(objects):
    """A 90 x 160 image whose mask holds ``objects``: (class, row, col) single pixels."""
    seg = np.zeros((90, 160), np.uint8)
    for cls, row, col in objects:
        seg[row, col] = cls
    img = np.arange(90 * 160 * 3, dtype=np.int64).reshape(90, 160, 3) % 251
    return dict(img=img.astype(np.uint8), gt_seg_map=seg, seg_fields=['gt_seg_map'],
                img_shape=(90, 160))


def _crop(cfg, frame, seed):
    np.random.seed(seed)
    return _build(cfg)(dict(frame, seg_fields=['gt_seg_map']))


@pytest.mark.parametrize('obj', [(1, 3, 4), (2, 85, 150), (1, 45, 80)])
def test_every_object_crop_holds_the_object_and_stays_in_the_image(obj):
    cfg = dict(type='ObjectCentredCrop', crop_size=(32, 48), object_prob=1.0)
    positions = set()
    for seed in range(40):
        frame = _frame([obj])
        out = _crop(cfg, frame, seed)
        assert out['img'].shape == (32, 48, 3) and out['gt_seg_map'].shape == (32, 48)
        assert out['img_shape'] == (32, 48)
        rows, cols = np.nonzero(out['gt_seg_map'] == obj[0])
        assert len(rows) == 1, seed
        # the image was cropped with the mask: the pixel's colour is the original one's
        assert np.array_equal(out['img'][rows[0], cols[0]], frame['img'][obj[1], obj[2]])
        positions.add((rows[0], cols[0]))
    if obj == (1, 45, 80):         # away from the borders, its place in the crop is drawn
        assert len(positions) > 10


def test_classes_are_drawn_evenly_not_by_pixel_count():
    frame = _frame([(2, 80, 150)])
    frame['gt_seg_map'][:40, :40] = 1           # 1,600 beacon pixels, 1 barrier pixel
    cfg = dict(type='ObjectCentredCrop', crop_size=(20, 20), object_prob=1.0)
    barrier = sum(np.any(_crop(cfg, frame, s)['gt_seg_map'] == 2) for s in range(200))
    assert 70 <= barrier <= 130


def test_without_objects_or_at_probability_zero_it_is_random_crop():
    for objects, prob in (([], 1.0), ([(1, 3, 4)], 0.0)):
        for seed in range(5):
            ours = _crop(dict(type='ObjectCentredCrop', crop_size=(32, 48), object_prob=prob),
                         _frame(objects), seed)
            np.random.seed(seed)
            np.random.rand()            # the draw of object_prob comes first
            theirs = _build(dict(type='RandomCrop', crop_size=(32, 48)))(
                dict(_frame(objects), seg_fields=['gt_seg_map']))
            assert np.array_equal(ours['img'], theirs['img'])


def test_bad_arguments_and_missing_masks_are_refused():
    with pytest.raises(ValueError, match='object_prob'):
        _build(dict(type='ObjectCentredCrop', crop_size=(8, 8), object_prob=1.5))
    with pytest.raises(ValueError, match='object_classes'):
        _build(dict(type='ObjectCentredCrop', crop_size=(8, 8), object_classes=()))
    with pytest.raises(KeyError, match='LoadAnnotations'):
        _build(dict(type='ObjectCentredCrop', crop_size=(8, 8)))(
            dict(img=np.zeros((16, 16, 3), np.uint8)))
