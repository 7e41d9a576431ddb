"""How well an anchor-based LiDAR config's anchors cover a split's ground truth
(``tools/anchor_coverage.py``): per class, the best anchor IoU of each GT box by the config's
own assigner IoU calculator, summarised against the assigner's thresholds by box length and
yaw. The GT boxes are the infos' LiDAR boxes (``bbox_3d_lidar``: x y z_bottom l w h yaw, the
frame and layout of the anchors)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def build_parts(cfg):
    """The head's anchor generator, the feature map size and the per-class assigners."""
    from mmdet3d.registry import TASK_UTILS
    model = cfg.model
    head = model.get('bbox_head') or model.pts_bbox_head
    train_cfg = model.get('train_cfg') or {}
    assigners = train_cfg.get('assigner') or train_cfg.get('pts', {}).get('assigner')
    if not isinstance(assigners, list):     # one assigner for every anchor range
        assigners = [assigners] * len(head.anchor_generator.ranges)
    voxel = model.data_preprocessor.voxel_layer
    pc_range, size = voxel.point_cloud_range, voxel.voxel_size
    nx = round((pc_range[3] - pc_range[0]) / size[0])
    ny = round((pc_range[4] - pc_range[1]) / size[1])
    stride = head_stride(model)
    # _scope_: the build must not follow a default scope another library left current
    generator = TASK_UTILS.build(dict(head.anchor_generator, _scope_='mmdet3d'))
    featmap = (round(ny / stride), round(nx / stride))
    return generator, featmap, assigners, list(head.anchor_generator.ranges)


def head_stride(model) -> float:
    """Voxel cells per head cell: the middle encoder's downsampling (a pillar scatter keeps the
    grid, a SECOND sparse encoder halves it at every stage after the first) times the backbone's
    first stride over the neck's first upsampling (PointPillars 1 * 2 / 1, MVXNet 8 * 1 / 1)."""
    middle = model.get('middle_encoder') or model.pts_middle_encoder
    backbone = model.get('backbone') or model.pts_backbone
    neck = model.get('neck') or model.pts_neck
    if middle.type == 'PointPillarsScatter':
        down = 1
    elif middle.type == 'SparseEncoder':
        import inspect

        from mmdet3d.models.middle_encoders import SparseEncoder
        default = inspect.signature(SparseEncoder).parameters['encoder_channels'].default
        down = 2 ** (len(middle.get('encoder_channels', default)) - 1)
    else:
        raise ValueError(f'head stride of a {middle.type} middle encoder is not known')
    return down * backbone.layer_strides[0] / neck.upsample_strides[0]


def anchor_slots(cfg, num_classes: int) -> list[list[int]]:
    """Per class, the anchor ranges (and their assigners) its boxes are matched against: its
    own with mmdet3d's ``assign_per_class`` (range i is class i), every one without it."""
    head = cfg.model.get('bbox_head') or cfg.model.pts_bbox_head
    num_ranges = len(head.anchor_generator.ranges)
    if head.get('assign_per_class', False):
        if num_ranges != num_classes:
            raise ValueError(f'assign_per_class needs one anchor range per class, got '
                             f'{num_ranges} for {num_classes}')
        return [[c] for c in range(num_classes)]
    return [list(range(num_ranges))] * num_classes


def class_assigner(assigners: list, slots: list[int]) -> dict:
    """The thresholds a class's boxes meet: those of its anchor ranges, which must agree."""
    keys = ('pos_iou_thr', 'neg_iou_thr', 'min_pos_iou')
    first = assigners[slots[0]]
    for s in slots[1:]:
        if any(assigners[s][k] != first[k] for k in keys):
            raise ValueError('anchor ranges matched against one class have different assigner '
                             'thresholds; coverage per range is not implemented')
    return first


def coverage(cfg, data_root: Path, split: str, max_frames: int) -> dict:
    """Per class, :func:`summarize` of the split's first ``max_frames`` frames."""
    from rzdg.format import CLASSES
    from rzdg.utils.safe_pickle import load_pickle
    infos = load_pickle(data_root / f'rzdg_infos_{split}.pkl')['data_list'][:max_frames]
    assigners = build_parts(cfg)[2]
    slots = anchor_slots(cfg, len(CLASSES))
    return {name: summarize(table, class_assigner(assigners, slots[CLASSES.index(name)]))
            for name, table in best_anchor_ious(cfg, infos).items()}


def best_anchor_ious(cfg, infos) -> dict[str, np.ndarray]:
    """``{class: (n, 3) rows of length_m, yaw_rad, best anchor IoU}`` of the GT boxes inside the
    class's anchor range (LiDAR x, y), by the class's assigner IoU calculator."""
    import torch
    from mmdet3d.registry import TASK_UTILS
    from rzdg.format import CLASSES
    generator, featmap, assigners, ranges = build_parts(cfg)
    anchors = generator.grid_anchors([featmap], device='cpu')[0]   # (..., ranges * sizes, rots, 7)
    per_range = anchors.shape[-3] // len(ranges)
    slots = anchor_slots(cfg, len(CLASSES))
    out = {}
    for c, name in enumerate(CLASSES):
        cls_anchors = torch.cat([anchors[..., s * per_range:(s + 1) * per_range, :, :]
                                 .reshape(-1, 7) for s in slots[c]])
        calc = TASK_UTILS.build(dict(assigners[slots[c][0]]['iou_calculator'],
                                     _scope_='mmdet3d'))
        rows = []
        for info in infos:
            boxes = lidar_gt_boxes(info, c)
            if not boxes:
                continue
            boxes = torch.tensor(boxes, dtype=torch.float32)
            lo, hi = ranges[slots[c][0]][:2], ranges[slots[c][0]][3:5]     # LiDAR x, y
            inside = ((boxes[:, 0] >= lo[0]) & (boxes[:, 0] < hi[0]) &
                      (boxes[:, 1] >= lo[1]) & (boxes[:, 1] < hi[1]))
            boxes = boxes[inside]
            if len(boxes):
                best = calc(boxes, cls_anchors).max(dim=1).values
                rows.append(np.c_[boxes[:, 3].numpy(), boxes[:, 6].numpy(), best.numpy()])
        if rows:
            out[name] = np.concatenate(rows)
    return out


def lidar_gt_boxes(info: dict, label: int) -> list:
    """The frame's GT boxes of class ``label`` in LiDAR (mmdet3d order x y z_bottom l w h yaw);
    ``bbox_3d`` is the camera box (x y z l h w ry) and would score l x h footprints."""
    return [i['bbox_3d_lidar'] for i in info['instances'] if i['bbox_label_3d'] == label]


def summarize(table: np.ndarray, assigner: dict) -> dict:
    length, yaw, best = table.T
    from mmdet3d.structures import limit_period
    yaw_deg = np.degrees(np.abs(limit_period(yaw, 0.5, np.pi)))   # 0..90 deg from the x axis
    thr = {'min_pos_iou': assigner['min_pos_iou'], 'pos_iou_thr': assigner['pos_iou_thr']}

    def shares(mask):
        return {'n': int(mask.sum()), 'median_best_iou': float(np.median(best[mask])),
                **{f'below_{k}': float(np.mean(best[mask] < v)) for k, v in thr.items()}}
    by_length = {f'{lo:g}-{hi:g} m': (length >= lo) & (length < hi)
                 for lo, hi in ((0, 1.2), (1.2, 1.9), (1.9, 2.6), (2.6, 9))}
    by_yaw = {f'{lo}-{hi} deg': (yaw_deg >= lo) & (yaw_deg < hi + (hi == 90))
              for lo, hi in ((0, 15), (15, 35), (35, 55), (55, 75), (75, 90))}
    return {'all': shares(np.ones_like(best, bool)),
            'by_length': {k: shares(m) for k, m in by_length.items() if m.any()},
            'by_yaw': {k: shares(m) for k, m in by_yaw.items() if m.any()}}
