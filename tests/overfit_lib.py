"""Overfit runs for tests/overfit/test_overfit.py: a reduced model trained on a tiny labelled fixture
until it reproduces its labels, then evaluated on the same frames with tools/test.py."""
from __future__ import annotations

import time
from pathlib import Path

from mmengine.runner import Runner

from cfg_fixture import overfit, shrink_images, shrink_lidar_grid

# RZDG_OVERFIT_BREAK: train on labels with one convention broken (the evaluation keeps the true
# ones); the overfit test of that model must then fail
BREAKS = {'swap_lw': 'PointPillars, MVXNet: l and w of every LiDAR box swapped',
          'smoke_depth': 'SMOKE: every camera box at 1.2 x its depth along its viewing ray',
          'seg_zero_label': 'segmenters: training masks read with reduce_zero_label flipped on '
                            '(background ignored, every class one lower)'}


def overfit_break() -> str:
    """The RZDG_OVERFIT_BREAK asked for ('' for none)."""
    import os
    wanted = os.environ.get('RZDG_OVERFIT_BREAK', '')
    if wanted and wanted not in BREAKS:
        raise ValueError(f'RZDG_OVERFIT_BREAK={wanted!r}: known are {sorted(BREAKS)}')
    return wanted


def overfit_fixture(root: Path) -> Path:
    """A train scene (and a val scene) of 16 consecutive key frames of RZDG-Sim's compact
    layout, with the benchmark's 64 x 1024 LiDAR (the CPU recipe's; the paper's 128 x 2048 made
    a step 1.7x dearer and the 700-iteration overfit matched 91 % of the beacons instead of
    98 %) and labels at the camera's native 1280x720 (KITTI difficulty reads 2D box heights: at
    320x180 nearly every object is ignored).

    Why 16 frames, not 2: KITTI AP40 samples precision at one score threshold per true
    positive, so with N < 40 moderate objects of a class it cannot exceed N / 40; seed 0's
    train scene holds 57 beacons and 46 barriers."""
    from rzdg.sim import generate_dataset
    from rzdg.apis import create_infos
    generate_dataset(root, preset='small', scenes=2, frames=16, seed=0, progress=False,
                     overwrite=True, image_size=(1280, 720), lidar_beams=64,
                     lidar_columns=1024)
    create_infos(root)
    return root


def run_overfit(config: str, root: Path, work_dir: Path, iterations: int, reduce=None,
                bn_momentum: float | None = 0.1, lr: float | None = None,
                train: bool = True, decay_at: float | None = None, cosine: bool = False,
                train_ann_file: str | None = None) -> dict:
    """Train ``config`` (``reduce(cfg)`` applied) on the fixture's train frames, then test on
    the same frames; returns tools/test.py's metrics plus ``train_s``. ``train=False`` tests
    the checkpoint an earlier run left in ``work_dir`` on ``root``. The learning rate is constant,
    drops 10x at ``decay_at`` (a fraction of ``iterations``) or, with ``cosine``, anneals to
    zero. ``train_ann_file`` trains on other infos of the same frames (a broken convention)
    while the evaluation keeps the true labels."""
    from rzdg.apis import build_test_config, build_train_config, run_test

    def prepare(cfg):
        overfit(cfg, root, iterations, bn_momentum=bn_momentum)
        if decay_at is not None:
            step = round(decay_at * iterations)
            cfg.param_scheduler = [dict(type='MultiStepLR', milestones=[step], gamma=0.1,
                                        by_epoch=False, begin=0, end=iterations)]
        elif cosine:
            cfg.param_scheduler = [dict(type='CosineAnnealingLR', T_max=iterations - 1,
                                        eta_min=0.0, by_epoch=False, begin=0, end=iterations)]
        if reduce is not None:
            reduce(cfg)
        if lr is not None:
            cfg.optim_wrapper.optimizer.lr = lr
        return cfg

    from rzdg.utils.cpu_malloc import keep_freed_memory_on_cpu
    keep_freed_memory_on_cpu()          # as tools/train.py on a CPU
    train_s = 0.0
    if train:
        cfg = prepare(build_train_config(config, work_dir=work_dir / 'train'))
        if train_ann_file is not None:
            innermost(cfg.train_dataloader.dataset).ann_file = train_ann_file
        start = time.perf_counter()
        Runner.from_cfg(cfg).train()
        train_s = time.perf_counter() - start
    ckpt = work_dir / 'train' / f'iter_{iterations}.pth'
    tcfg = prepare(build_test_config(config, ckpt,
                                     work_dir=work_dir / ('test' if train else 'retest')))
    metrics = run_test(tcfg)
    return dict(metrics, train_s=train_s)


def matched_share(root: Path, pred_dir: Path, split: str = 'train', iou: float = 0.5,
                  min_score: float = 0.1, criterion: str = 'iou3d') -> dict:
    """Per class, the share of the split's GT boxes that a detection scoring at least
    ``min_score`` matches at 3D IoU >= ``iou`` (``criterion='centre'``: at a BEV centre
    distance <= ``iou`` m), one-to-one, greedy by score (rzdg/evaluation/detection_matching.py),
    from tools/test.py's prediction files."""
    from rzdg.evaluation.detection_errors import analyze_matching
    from rzdg.evaluation.detection_matching import Matcher
    frames = _frames(root, pred_dir, split)
    recall = analyze_matching(frames, Matcher(criterion, iou), thresholds=(min_score,))['recall']
    return {cls: recall[cls]['all']['recall'][f'{min_score:g}'] for cls in CLASSES}


def detections_per_gt(root: Path, pred_dir: Path, split: str = 'train',
                      min_score: float = 0.1) -> dict:
    """Per class, detections scoring at least ``min_score`` per GT box of the split: a detector
    scattering boxes could match GT by chance, this bounds it."""
    frames = _frames(root, pred_dir, split)
    out = {}
    for cls in CLASSES:
        dets = sum(int(((f.det_classes == cls) & (f.det_scores >= min_score)).sum())
                   for f in frames)
        out[cls] = dets / max(1, sum(int((f.gt_classes == cls).sum()) for f in frames))
    return out


CLASSES = ('road_beacon', 'barrier')


def _frames(root, pred_dir, split):
    from rzdg.format import RZDGRoot
    from rzdg.evaluation.detection_frames import load_frames
    return load_frames(RZDGRoot(root), split, Path(pred_dir), progress=False)


def innermost(dataset_cfg):
    """The dataset inside RepeatDataset / CBGS wrappers."""
    while 'dataset' in dataset_cfg:
        dataset_cfg = dataset_cfg['dataset']
    return dataset_cfg


def write_swapped_length_width(root: Path, split: str = 'train') -> str:
    """A copy of the split's infos with l and w of every LiDAR box (``bbox_3d_lidar``, the
    boxes a LiDAR detector trains on) swapped; returns its file name under ``root``."""
    from rzdg.utils.io import atomic_dump_pickle
    from rzdg.utils.safe_pickle import load_pickle
    infos = load_pickle(Path(root) / f'rzdg_infos_{split}.pkl')
    for info in infos['data_list']:
        for inst in info['instances']:
            box = list(inst['bbox_3d_lidar'])
            box[3], box[4] = box[4], box[3]
            inst['bbox_3d_lidar'] = box
    name = f'rzdg_infos_{split}_swapped_lw.pkl'
    atomic_dump_pickle(Path(root) / name, infos)
    return name


def small_pointpillars(cfg):
    """PointPillars on the fixture's 0-30.72 m x +-15.36 m with a 16/32/64 backbone."""
    shrink_lidar_grid(cfg)
    model = cfg.model
    model.backbone.out_channels = [16, 32, 64]
    model.neck.in_channels = [16, 32, 64]
    model.neck.out_channels = [32, 32, 32]
    model.bbox_head.in_channels = model.bbox_head.feat_channels = 96
    return cfg


def small_mvxnet(scale=(320, 180), sparse_width: int = 16, neck_upsample=None,
                 img_width: int = 64, pts_width: int = 64, sparse_stages: int = 4,
                 bev_strides=(1, 2)):
    """MVXNet on the fixture's grid (:func:`shrink_lidar_grid`, the recipe's 0.05 m voxels) with
    a ResNet-18 ``img_width`` channels wide at its first stage (mmdet's 64) and a FPN of
    ``img_width`` channels, whose BN trains; point fusion and SECOND / SECONDFPN
    ``pts_width`` wide (SECOND ``pts_width`` / 2 ``pts_width``), a sparse encoder
    ``sparse_width`` channels wide at its first level (mmdet3d's 16) with ``sparse_stages``
    stages (mmdet3d's 4: the BEV at 1/8 of the voxel grid; 3: at 1/4), a SECOND of one level
    of 3 blocks per ``bev_strides`` entry (the recipe's (1, 2); (2, 2, 2) adds a coarser level
    for context), and a head of ``len(bev_strides) * pts_width`` channels on SECONDFPN's
    ``neck_upsample`` (default: every level back to 1/4 of the voxel grid, anchors 4 voxels
    apart as in the recipe); images at ``scale`` in training and test (the overfit drops the
    recipe's multi-scale resize, so a fixed one takes its place)."""
    def reduce(cfg):
        shrink_lidar_grid(cfg)
        shrink_images(cfg, scale)
        model = cfg.model
        bn = dict(type='BN', requires_grad=True)
        model.img_backbone.update(depth=18, base_channels=img_width, frozen_stages=-1,
                                  norm_cfg=bn, norm_eval=False, style='pytorch', init_cfg=None)
        model.img_neck.update(in_channels=[img_width * 2 ** k for k in range(4)],
                              out_channels=img_width, norm_cfg=bn)
        model.pts_voxel_encoder.fusion_layer.update(img_channels=img_width,
                                                    mid_channels=pts_width,
                                                    out_channels=pts_width)
        w = sparse_width
        if sparse_stages not in (3, 4):
            raise ValueError(f'sparse_stages: 3 or 4, got {sparse_stages}')
        channels = ((w,), (2 * w,) * 3, (4 * w,) * 3, (4 * w,) * 3)[:sparse_stages]
        paddings = ((1,), (1, 1, 1), (1, 1, 1), ((0, 1, 1), 1, 1))[:sparse_stages]
        model.pts_middle_encoder.update(in_channels=pts_width, base_channels=w,
                                        output_channels=8 * w, encoder_channels=channels,
                                        encoder_paddings=paddings)
        # the encoder's z cells (41 -> 21 -> 11 [-> 5], then conv_out's stride 2) x channels
        model.pts_backbone.in_channels = (2 if sparse_stages == 4 else 5) * 8 * w
        levels = len(bev_strides)
        widths = [pts_width * min(2 ** k, 2) for k in range(levels)]
        upsample = neck_upsample
        if upsample is None:             # each level's stride back to 4 voxels (the recipe's)
            stride, upsample = 2 ** (sparse_stages - 1), []
            for s in bev_strides:
                stride *= s
                upsample.append(stride // 4)
        model.pts_backbone.update(layer_nums=[3] * levels, layer_strides=list(bev_strides),
                                  out_channels=widths)
        model.pts_neck.update(in_channels=widths, out_channels=[pts_width] * levels,
                              upsample_strides=list(upsample))
        model.pts_bbox_head.update(in_channels=levels * pts_width,
                                   feat_channels=levels * pts_width)
        train = innermost(cfg.train_dataloader.dataset)
        if not any(step['type'] in ('Resize', 'RandomResize') for step in train.pipeline):
            at = next(k for k, step in enumerate(train.pipeline)
                      if step['type'] == 'LoadImageFromFile') + 1
            train.pipeline = [*train.pipeline[:at],
                              dict(type='Resize', scale=scale, keep_ratio=True),
                              *train.pipeline[at:]]
        return cfg
    return reduce


def seg_overfit_frames(root: Path, frames=('000012', '000013')) -> Path:
    """Two frames of the fixture's train scene near the work zone as ``ImageSets/seg_overfit``
    (barriers cover 12-22 K pixels there, as in the paper's real frames)."""
    path = Path(root) / 'ImageSets' / 'seg_overfit.txt'
    path.write_text(''.join(f'{f}\n' for f in frames))
    return path


def segmenter_overfit(config: str, reducer, root: Path, work_dir: Path, iterations: int,
                      lr: float, record_property) -> dict:
    """A segmenter overfit (test_overfit_segformer.py, test_overfit_deeplab.py): ``reducer`` at
    320x180 on the two overfit frames, ``lr`` dropped 10x at 75 %; its IoUs recorded for
    ``make test RECORD=1`` and returned with tools/test.py's other metrics."""
    seg_overfit_frames(root)
    metrics = run_overfit(config, root, work_dir, iterations, lr=lr, decay_at=0.75,
                          reduce=reducer((320, 180), overfit_break()))
    record_property('rzdg_measured', {k: round(float(metrics[k]), 2) for k in
                                      ('mIoU', 'IoU.road_beacon', 'IoU.barrier', 'train_s')
                                      if k in metrics})
    return metrics


def small_segmenter(scale=(640, 360), broken: str = ''):
    """Train and test at ``scale`` (the masks are scored at native size), batch 2 of the two
    overfit frames, no padding to the recipe's crop; ``broken='seg_zero_label'`` trains on
    masks read with ``reduce_zero_label`` (the evaluation keeps the true ones)."""
    def reduce(cfg):
        train = [dict(type='LoadImageFromFile'), dict(type='LoadAnnotations'),
                 dict(type='Resize', scale=scale, keep_ratio=True), dict(type='PackSegInputs')]
        test = [dict(type='LoadImageFromFile'), dict(type='Resize', scale=scale, keep_ratio=True),
                dict(type='LoadAnnotations'), dict(type='PackSegInputs')]
        for name, pipeline in (('train_dataloader', train), ('val_dataloader', test),
                               ('test_dataloader', test)):
            dataset = cfg[name].dataset
            while 'dataset' in dataset:
                dataset = dataset['dataset']
            dataset.update(ann_file='ImageSets/seg_overfit.txt', pipeline=pipeline,
                           frame_stride=1)
        if broken == 'seg_zero_label':
            innermost(cfg.train_dataloader.dataset).reduce_zero_label = True
        cfg.train_dataloader.batch_size = 2
        cfg.model.data_preprocessor.size = None
        cfg.model.data_preprocessor.size_divisor = 32
        return cfg
    return reduce


def small_deeplab(scale=(320, 180), broken: str = ''):
    """``small_segmenter`` on a DeepLabv3+ whose dilated ResNet-50 becomes a ResNet-18 with the
    recipe's output stride 16 and narrower ASPP / decoder / auxiliary heads: the same model type,
    heads and OHEM loss at a fraction of a step's cost (the overfit tests conventions, not
    capacity)."""
    segmenter = small_segmenter(scale, broken)

    def reduce(cfg):
        segmenter(cfg)
        cfg.model.backbone.depth = 18
        cfg.model.decode_head.update(in_channels=512, channels=64, c1_in_channels=64,
                                     c1_channels=16)
        cfg.model.auxiliary_head.update(in_channels=256, channels=32)
        return cfg
    return reduce


def register_narrow_dla(channels) -> str:
    """mmdet3d's DLA-34 with other ``channels`` (6 levels; half width: 8 ... 256), registered in
    mmdet3d's registry under the returned name: a fraction of the DLA-34's compute for the
    overfit test's CPU budget."""
    from mmdet3d.models.backbones.dla import DLANet
    from mmdet3d.registry import MODELS
    block, levels, _ = DLANet.arch_settings[34]
    name = 'NarrowDLANet' + '_'.join(str(c) for c in channels)

    class NarrowDLANet(DLANet):
        arch_settings = {34: (block, levels, tuple(channels))}

    MODELS.register_module(name=name, module=NarrowDLANet, force=True)
    return name


HALF_DLA_CHANNELS = (8, 16, 32, 64, 128, 256)


def small_smoke(scale=(320, 180), batch_size: int = 2, channels=HALF_DLA_CHANNELS,
                gn_groups: int = 8):
    """SMOKE with a narrow DLA-34 (:func:`register_narrow_dla`, GN of ``gn_groups`` groups, the
    recipe's neck without DCN) and 64-channel head branches, trained and tested at ``scale``,
    batch ``batch_size``. Coder, priors, losses and label handling are the recipe's; boxes are
    decoded back to the native camera, so labels stay native."""
    def reduce(cfg):
        gn = dict(type='GN', num_groups=gn_groups)
        model = cfg.model
        model.backbone.update(type=register_narrow_dla(channels), norm_cfg=gn)
        model.neck.update(in_channels=list(channels), norm_cfg=gn)
        width = channels[model.neck.start_level]
        model.bbox_head.update(in_channels=width, feat_channels=width, cls_branch=(64,),
                               reg_branch=((64,),))
        for name in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
            dataset = innermost(cfg[name].dataset)
            dataset.pipeline = [dict(step, img_scale=scale) if step['type'] == 'AffineResize'
                                else step for step in dataset.pipeline]
        cfg.train_dataloader.batch_size = batch_size
        return cfg
    return reduce


def write_scaled_depth(root: Path, factor: float, split: str = 'train') -> str:
    """A copy of the split's infos with every camera box moved along its viewing ray to
    ``factor`` x its depth (the 2D centre stays: the labels of a wrong focal length or depth
    prior); returns its file name under ``root``."""
    from rzdg.utils.io import atomic_dump_pickle
    from rzdg.utils.safe_pickle import load_pickle
    infos = load_pickle(Path(root) / f'rzdg_infos_{split}.pkl')
    for info in infos['data_list']:
        for inst in [*info['instances'], *(i for v in info['cam_instances'].values() for i in v)]:
            box = list(inst['bbox_3d'])
            box[:3] = [factor * v for v in box[:3]]
            inst['bbox_3d'] = box
            inst['depth'] = factor * inst['depth']
    name = f'rzdg_infos_{split}_depth_x{factor:g}.pkl'
    atomic_dump_pickle(Path(root) / name, infos)
    return name
