# MVXNet (PointFusion of ResNet-50/FPN image features into a dynamic-voxel SECOND) for road
# beacons and barriers; the architecture of mmdet3d's KITTI MVXNet with two classes. No
# downloads: set `pretrained_img` to a local ResNet-50 (caffe) / Faster R-CNN checkpoint.
pretrained_img = None
# mmdet3d's KITTI MVXNet freezes the image branch's BN and first stage over pretrained weights.
# From random weights a frozen BN is the identity and mmdet's zero-initialised last BN of every
# residual block stays 0, so no residual branch could train (FrozenNormCheckHook refuses that):
# without pretrained weights the image norms train
img_norm = dict(type='BN', requires_grad=not pretrained_img)
voxel_size = [0.05, 0.05, 0.1]
# the dataset's point_cloud_range (configs/_base_/datasets/rzdg_3d_fusion.py); the sparse grid
# is (z, y, x) = (4 / 0.1 + 1, 80 / 0.05, 70.4 / 0.05)
fusion_range = [0, -40, -3, 70.4, 40, 1]
# [l, w, h] per anchor (dataset statistics): a beacon and one mean barrier, each matched only
# against its own class. PointPillars' two barrier lengths (pointpillars_rzdg.py) cover fence
# panels better (barriers below pos_iou_thr on the CPU grid: 2.7 % instead of 7.2 %,
# tools/anchor_coverage.py on tuning seed 7), but with them and assign_per_class=False the
# reduced MVXNet's overfit matched 23 % of the beacons instead of 98 % (barriers 93 % / 96 %;
# benchmarks/results/mvxnet_overfit_trials.json, last two rows), so MVXNet keeps these two
beacon_size, barrier_size = [0.3, 0.36, 1.03], [2.14, 0.41, 1.29]
anchor_sizes = [beacon_size, barrier_size]
ground_z = -1.95

model = dict(
    type='DynamicMVXFasterRCNN',
    data_preprocessor=dict(
        type='Det3DDataPreprocessor', voxel=True, voxel_type='dynamic',
        voxel_layer=dict(max_num_points=-1, point_cloud_range=fusion_range,
                         voxel_size=voxel_size, max_voxels=(-1, -1)),
        mean=[102.9801, 115.9465, 122.7717], std=[1.0, 1.0, 1.0], bgr_to_rgb=False,
        pad_size_divisor=32),
    img_backbone=dict(
        type='mmdet.ResNet', depth=50, num_stages=4, out_indices=(0, 1, 2, 3),
        frozen_stages=1 if pretrained_img else -1, norm_cfg=img_norm,
        norm_eval=bool(pretrained_img), style='caffe',
        init_cfg=dict(type='Pretrained', checkpoint=pretrained_img) if pretrained_img else None),
    img_neck=dict(type='mmdet.FPN', in_channels=[256, 512, 1024, 2048], out_channels=256,
                  norm_cfg=img_norm, num_outs=5),
    # mmdet3d's DynamicVFE, mapping voxels back to points without a canvas of the whole grid
    # (rzdg/models/dynamic_vfe.py; same weights)
    pts_voxel_encoder=dict(
        type='LookupDynamicVFE', in_channels=4, feat_channels=[64, 64], with_distance=False,
        voxel_size=voxel_size, with_cluster_center=True, with_voxel_center=True,
        point_cloud_range=fusion_range,
        fusion_layer=dict(type='PointFusion', img_channels=256, pts_channels=64,
                          mid_channels=128, out_channels=128, img_levels=[0, 1, 2, 3, 4],
                          align_corners=False, activate_out=True, fuse_out=False)),
    pts_middle_encoder=dict(type='SparseEncoder', in_channels=128,
                            sparse_shape=[41, 1600, 1408], order=('conv', 'norm', 'act')),
    pts_backbone=dict(type='SECOND', in_channels=256, layer_nums=[5, 5], layer_strides=[1, 2],
                      out_channels=[128, 256]),
    pts_neck=dict(type='SECONDFPN', in_channels=[128, 256], upsample_strides=[1, 2],
                  out_channels=[256, 256]),
    pts_bbox_head=dict(
        type='Anchor3DHead', num_classes=2, in_channels=512, feat_channels=512,
        use_direction_classifier=True,
        anchor_generator=dict(
            type='Anchor3DRangeGenerator',
            ranges=[[0, -40.0, ground_z, 70.4, 40.0, ground_z]] * len(anchor_sizes),
            sizes=anchor_sizes, rotations=[0, 1.57], reshape_out=False),
        assigner_per_size=True, diff_rad_by_sin=True, assign_per_class=True,
        bbox_coder=dict(type='DeltaXYZWLHRBBoxCoder'),
        loss_cls=dict(type='mmdet.FocalLoss', use_sigmoid=True, gamma=2.0, alpha=0.25,
                      loss_weight=1.0),
        loss_bbox=dict(type='mmdet.SmoothL1Loss', beta=1.0 / 9.0, loss_weight=2.0),
        loss_dir=dict(type='mmdet.CrossEntropyLoss', use_sigmoid=False, loss_weight=0.2)),
    train_cfg=dict(pts=dict(
        # small objects: the pedestrian / cyclist thresholds of KITTI MVXNet for both classes
        assigner=[dict(type='Max3DIoUAssigner', iou_calculator=dict(type='BboxOverlapsNearest3D'),
                       pos_iou_thr=0.35, neg_iou_thr=0.2, min_pos_iou=0.2, ignore_iof_thr=-1)
                  ] * len(anchor_sizes),
        allowed_border=0, pos_weight=-1, debug=False)),
    # BEV NMS at IoU 0.4 as PointPillars' (pointpillars_rzdg.py): barriers stand end to end
    # 0.1 m apart, and KITTI's 0.01 deletes a neighbour that a slightly long box touches
    test_cfg=dict(pts=dict(use_rotate_nms=True, nms_across_levels=False, nms_thr=0.4,
                           score_thr=0.1, min_bbox_size=0, nms_pre=100, max_num=100)))
