# MVXNet on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# Architecture, losses and AdamW are mvxnet_rzdg_sim.py's; only range, image size, batch and
# schedule change.
_base_ = ['./mvxnet_rzdg_sim.py']

# 0..44.8 m x +-14.4 m (paper 0..70.4 x +-40 m) at the paper's 0.05 m voxels: 896 x 576 cells
# instead of 1408 x 1600. KITTI difficulty ignores objects beyond ~25 m at 1280x720 anyway.
voxel_size = [0.05, 0.05, 0.1]
point_cloud_range = [0, -14.4, -3, 44.8, 14.4, 1]
ground_z = -1.95
model = dict(
    data_preprocessor=dict(voxel_layer=dict(point_cloud_range=point_cloud_range)),
    pts_voxel_encoder=dict(point_cloud_range=point_cloud_range),
    pts_middle_encoder=dict(sparse_shape=[41, 576, 896]),
    # head at 1/4 of the voxel grid (paper 1/8): anchors 0.2 m apart instead of 0.4 m. At 0.4 m
    # 18 % of beacons had no anchor above min_pos_iou and 59 % none above pos_iou_thr; at 0.2 m
    # 0 % / 1.1 % (tools/anchor_coverage.py, tuning seed 7, train split). The neck's 128 channels
    # (paper 256) pay for the larger map (step cost: benchmarks/results/cpu_step.json)
    pts_neck=dict(upsample_strides=[2, 4], out_channels=[128, 128]),
    pts_bbox_head=dict(in_channels=256, feat_channels=256, anchor_generator=dict(
        ranges=[[0, -14.4, ground_z, 44.8, 14.4, ground_z]] * len(_base_.anchor_sizes))))

# images at 640x360 (paper: random 640x360..1920x1080, test 1280x720)
train_pipeline = [
    dict(step, scale=[(512, 288), (768, 432)]) if step['type'] == 'RandomResize' else
    dict(step, point_cloud_range=point_cloud_range)
    if step['type'] in ('PointsRangeFilter', 'ObjectRangeFilter') else step
    for step in _base_.train_pipeline]
test_pipeline = [
    dict(step, scale=(640, 360)) if step['type'] == 'Resize' else
    dict(step, point_cloud_range=point_cloud_range) if step['type'] == 'PointsRangeFilter'
    else step for step in _base_.test_pipeline]
# batch 2 as the paper, 2 loader workers for 2 cores
train_dataloader = dict(batch_size=2, num_workers=2,
                        dataset=dict(dataset=dict(pipeline=train_pipeline)))
val_dataloader = dict(num_workers=1, dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader
# 1,500 iterations (paper 40 epochs) of the paper's warm-up + cosine AdamW, lr 1e-4 x 3 for
# the shorter run
max_iters = 1500
train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=max_iters,
                 val_interval=500)
optim_wrapper = dict(type='FiniteOptimWrapper', optimizer=dict(lr=3e-4))
# the seed-2026 benchmark's loss turned NaN at iteration 761-780 of 831 (lr 5e-6) and every
# weight with it: a non-finite update is skipped and its BN statistics restored, and the
# batch's samples are logged (rzdg/engine/finite_step.py)
custom_hooks = [*_base_.custom_hooks, dict(type='FiniteStepHook')]
param_scheduler = [
    dict(type='LinearLR', start_factor=0.1, by_epoch=False, begin=0, end=100),
    dict(type='CosineAnnealingLR', begin=0, T_max=max_iters, end=max_iters, by_epoch=False,
         eta_min=1e-6),
]
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=20, log_metric_by_epoch=False),
    checkpoint=dict(type='CheckpointHook', interval=500, by_epoch=False, max_keep_ckpts=1,
                    save_last=True))
log_processor = dict(by_epoch=False)
