# SMOKE (monocular) for road beacons and barriers: mmdet3d's KITTI SMOKE with two classes and
# priors from tools/dataset_stats.py on RZDG-Sim (see README). No ImageNet download: set
# `pretrained` to a local DLA-34 checkpoint to initialise the backbone.
_base_ = ['mmdet3d::_base_/models/smoke.py']

pretrained = None
model = dict(
    backbone=dict(init_cfg=dict(type='Pretrained', checkpoint=pretrained) if pretrained else None),
    bbox_head=dict(
        num_classes=2,
        bbox_coder=dict(
            # (mean, std) of the camera depth of the boxes
            base_depth=(47.5, 19.0),
            # per class (l, h, w) mean: road_beacon, barrier
            base_dims=((0.3, 1.03, 0.36), (2.14, 1.29, 0.41)))))
