"""Point a real config at a test fixture and shrink only what the CPU cannot afford.

Data roots, batch size, workers, epochs/iterations and (for the LiDAR grids) the point-cloud
range change; architecture, heads, losses, pipelines and evaluators stay those of the config.
"""
from __future__ import annotations

import copy

from mmengine.dataset import RepeatDataset
from mmengine.hooks import Hook
from mmengine.model import is_model_wrapper
from mmengine.registry import DATASETS, HOOKS
from torch.nn.modules.batchnorm import _BatchNorm

from rzdg.utils.config import walk_config, set_data_root

CPU_RANGE = [0, -15.36, -3, 30.72, 15.36, 1]   # covers the fixture's objects (6-30 m ahead)


def retarget(cfg, root: str, iterations: int = 2):
    """Use ``root`` (an RZDG fixture with infos) everywhere; keep every object for GT sampling;
    run ``iterations`` iterations and save a checkpoint after them."""
    set_data_root(cfg, root)
    for node in walk_config(cfg._cfg_dict):
        if 'sample_groups' in node:    # tiny fixture: keep every object for GT sampling
            node['prepare'] = dict(filter_by_difficulty=[],
                                   filter_by_min_points={c: 1 for c in node['classes']})
    for name in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        loader = cfg[name]
        loader.update(batch_size=1, num_workers=0, persistent_workers=False)
    cfg.train_cfg = dict(type='IterBasedTrainLoop', max_iters=iterations,
                         val_begin=iterations + 1)   # tools/test.py evaluates instead
    cfg.param_scheduler = []
    cfg.default_hooks.checkpoint = dict(type='CheckpointHook', interval=iterations,
                                        by_epoch=False)
    cfg.default_hooks.logger = dict(type='LoggerHook', interval=1)
    cfg.log_processor = dict(type='LogProcessor', window_size=1, by_epoch=False)
    return cfg


def shrink_lidar_grid(cfg, approx_range=CPU_RANGE):
    """Smaller BEV grid, same voxel size: fewer pillars for a CPU step. The grid stays a
    multiple of 16 cells, as the sparse / SECOND backbones' strides need."""
    model = cfg.model
    voxel_layer = model.data_preprocessor.voxel_layer
    voxel = voxel_layer.voxel_size
    cell_x, cell_y = 16 * voxel[0], 16 * voxel[1]
    x_max = cell_x * round(approx_range[3] / cell_x)
    y_half = cell_y * round(approx_range[4] / cell_y)
    point_range = [0, -y_half, approx_range[2], x_max, y_half, approx_range[5]]
    voxel_layer.point_cloud_range = point_range
    for key in ('voxel_encoder', 'pts_voxel_encoder'):
        if key in model:
            model[key].point_cloud_range = point_range
    nx, ny = round(x_max / voxel[0]), round(2 * y_half / voxel[1])
    if 'middle_encoder' in model:
        model.middle_encoder.output_shape = [ny, nx]
    if 'pts_middle_encoder' in model:
        nz = round((point_range[5] - point_range[2]) / voxel[2]) + 1
        model.pts_middle_encoder.sparse_shape = [nz, ny, nx]
    head = model.get('bbox_head') or model.get('pts_bbox_head')
    head.anchor_generator.ranges = [[*point_range[:2], r[2], *point_range[3:5], r[5]]
                                    for r in head.anchor_generator.ranges]
    return cfg


def shrink_images(cfg, scale=(320, 180)):
    """Resize images to the fixture's own size instead of up-sampling them to 1280x720."""
    for node in walk_config(cfg._cfg_dict):
        if node.get('type') == 'AffineResize':
            node['img_scale'] = scale
        elif node.get('type') == 'Resize' and 'scale' in node:
            node['scale'] = scale
        elif node.get('type') == 'RandomResize':
            node['scale'] = [scale, (scale[0] * 5 // 4, scale[1] * 5 // 4)]
    return cfg


def shrink_for_cpu(cfg):
    """The CPU reductions that apply to this config's model."""
    if 'voxel_layer' in cfg.model.get('data_preprocessor', {}):
        shrink_lidar_grid(cfg)
    return shrink_images(cfg)


AUGMENTATIONS = ('ObjectSample', 'RandomFlip3D', 'GlobalRotScaleTrans', 'RandomShiftScale',
                 'RandomResize', 'RandomCrop', 'ObjectCentredCrop', 'RandomFlip',
                 'PhotoMetricDistortion', 'PointShuffle')


def overfit(cfg, root: str, iterations: int, split: str = 'train', bn_momentum: float = None):
    """Train on ``split`` without augmentation and evaluate on the same frames: the model must
    reproduce its own labels. ``bn_momentum`` lets BN running statistics converge within a
    short run (a BN of momentum 0.01 needs ~500 steps before eval mode matches train mode)."""
    retarget(cfg, root, iterations)
    for name in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        dataset = cfg[name].dataset
        if name == 'train_dataloader':
            # one long epoch: mmengine's iteration loop sleeps 2 s at every epoch end; each
            # frame through the (augmentation-free, deterministic) pipeline once
            cfg[name].dataset = dict(type='MemoRepeatDataset', times=iterations * 2,
                                     dataset=dataset.get('dataset', dataset))
            dataset = cfg[name].dataset
        while 'dataset' in dataset:           # RepeatDataset
            dataset = dataset['dataset']
        if 'pipeline' in dataset and name == 'train_dataloader':
            dataset.pipeline = [s for s in dataset.pipeline if s['type'] not in AUGMENTATIONS]
        if str(dataset.get('ann_file', '')).endswith('.pkl'):
            dataset.ann_file = f'rzdg_infos_{split}.pkl'
        if name == 'train_dataloader':
            cfg[name].sampler = dict(type='DefaultSampler', shuffle=False)
    for key in ('val_evaluator', 'test_evaluator'):
        metrics = cfg[key] if isinstance(cfg[key], list) else [cfg[key]]
        for metric in metrics:
            if str(metric.get('ann_file', '')).endswith('_val.pkl'):
                metric['ann_file'] = metric['ann_file'][:-len('val.pkl')] + f'{split}.pkl'
    if bn_momentum is not None:
        # on the built model: configured BNs and those taking a class default no config key
        # reaches (SECOND, pillar / voxel encoders, MVXNet's SparseEncoder and PointFusion: 0.01)
        cfg.custom_hooks = [*cfg.get('custom_hooks', []),
                            dict(type='OverfitBNMomentumHook', momentum=bn_momentum)]
    cfg.randomness = dict(seed=0)     # a short run's outcome varies with the seed: fix it
    return cfg


@DATASETS.register_module()
class MemoRepeatDataset(RepeatDataset):
    """mmengine's RepeatDataset that runs each frame through the pipeline once and then hands
    out copies: an overfit's pipeline has no augmentation, so every repeat would decode the same
    images and points again (SMOKE's overfit: two 1280x720 PNGs, 36 ms, per 0.2 s step)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._samples = {}

    def __getitem__(self, idx):
        self.full_init()
        sample_idx = self._get_ori_dataset_idx(idx)
        if sample_idx not in self._samples:
            self._samples[sample_idx] = self.dataset[sample_idx]
        return copy.deepcopy(self._samples[sample_idx])


@HOOKS.register_module()
class OverfitBNMomentumHook(Hook):
    """Before training, every batch norm of the built model gets ``momentum``."""

    def __init__(self, momentum: float):
        self.momentum = momentum

    def before_train(self, runner) -> None:
        model = runner.model.module if is_model_wrapper(runner.model) else runner.model
        for module in model.modules():
            if isinstance(module, _BatchNorm):
                module.momentum = self.momentum


def build_schedule(cfg, model):
    """The config's optimizer wrapper and parameter schedulers built as mmengine's Runner builds
    them (a stray key, e.g. ``_delete_`` inside a list item, fails here instead of after a
    benchmark's data loading)."""
    from mmengine.optim import build_optim_wrapper
    from mmengine.registry import PARAM_SCHEDULERS
    optim_wrapper = build_optim_wrapper(model, cfg.optim_wrapper)
    schedulers = cfg.get('param_scheduler') or []
    if isinstance(schedulers, dict):
        schedulers = [schedulers]
    built = []
    for spec in schedulers:
        spec = dict(spec)
        if spec.pop('convert_to_iter_based', False):     # as the Runner does, epochs of 100
            cls = PARAM_SCHEDULERS.get(spec.pop('type'))
            built.append(cls.build_iter_from_epoch(optim_wrapper, **spec, epoch_length=100))
        else:
            built.append(PARAM_SCHEDULERS.build(dict(spec, optimizer=optim_wrapper)))
    return optim_wrapper, built
