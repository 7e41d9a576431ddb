"""RZDG's data transforms: BlankImage removes the camera evidence and nothing else."""
import numpy as np
import pytest
import torch
from mmengine.config import Config

import rzdg.openmmlab  # noqa: F401  (registers the transforms)
from mmdet3d.registry import MODELS, TRANSFORMS
from rzdg.datasets.transforms import CAFFE_MEAN_BGR


def test_blank_image_normalises_to_zero_and_keeps_the_geometry():
    img = np.random.default_rng(0).integers(0, 256, (36, 64, 3), dtype=np.uint8)
    results = TRANSFORMS.build(dict(type='BlankImage'))(
        dict(img=img.copy(), img_shape=img.shape[:2], lidar2img=np.eye(4)))
    assert results['img'].shape == img.shape and results['img_shape'] == img.shape[:2]
    assert np.array_equal(results['lidar2img'], np.eye(4))
    # through the recipe's data preprocessor (caffe mean, std 1, BGR kept) the image is zero
    cfg = Config.fromfile('configs/mvxnet_rzdg_sim_cpu.py').model.data_preprocessor
    pre = MODELS.build(dict(type='Det3DDataPreprocessor', mean=cfg.mean, std=cfg.std,
                            bgr_to_rgb=cfg.bgr_to_rgb))
    assert tuple(cfg.mean) == CAFFE_MEAN_BGR
    batch = pre(dict(inputs=dict(img=[torch.from_numpy(results['img']).permute(2, 0, 1)])))
    assert torch.allclose(batch['inputs']['imgs'], torch.zeros(1), atol=1e-4)


def test_blank_image_refuses_what_it_cannot_blank():
    with pytest.raises(KeyError, match='LoadImageFromFile'):
        TRANSFORMS.build(dict(type='BlankImage'))(dict(points=None))
    with pytest.raises(ValueError, match='fill'):
        TRANSFORMS.build(dict(type='BlankImage', fill=(1, 2)))


def test_no_image_config_blanks_after_loading_and_changes_nothing_else():
    base = Config.fromfile('configs/mvxnet_rzdg_sim_cpu.py')
    ablation = Config.fromfile('configs/mvxnet_rzdg_sim_cpu_no_image.py')
    for name in ('val_dataloader', 'test_dataloader'):
        steps = [s['type'] for s in ablation[name].dataset.pipeline]
        assert steps.index('BlankImage') == steps.index('LoadImageFromFile') + 1
        assert [s for s in steps if s != 'BlankImage'] == [
            s['type'] for s in base[name].dataset.pipeline]
    assert ablation.model == base.model
    assert ablation.train_dataloader == base.train_dataloader
