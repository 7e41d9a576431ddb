# PointPillars on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py, `make learn`).
# Model, losses, assigners and augmentations are pointpillars_rzdg_sim.py's; only what the CPU
# cannot afford changes, each with its reason. Measured: ~1.6 s/iter at batch 4 on 2 cores.
_base_ = ['./pointpillars_rzdg_sim.py']

# 0.16 m pillars (paper 0.12 m) on 0..46.08 m x +-15.36 m (paper 0..69.12 x +-39.36 m): 288 x 192
# cells instead of 576 x 656, 6.8x fewer. KITTI difficulty ignores objects < 25 px tall, i.e.
# beyond ~25 m at 1280x720, so the evaluated objects all lie inside this range.
voxel_size = [0.16, 0.16, 4]
point_cloud_range = [0, -15.36, -3, 46.08, 15.36, 1]
ground_z = -1.95
model = dict(
    # at most 16 points per pillar (paper 32): the pillar net's padded (pillars, points, 64)
    # tensor and its BN were a third of a CPU step; 64-beam pillars rarely hold more
    data_preprocessor=dict(voxel_layer=dict(
        point_cloud_range=point_cloud_range, voxel_size=voxel_size, max_num_points=16,
        max_voxels=(12000, 20000))),
    voxel_encoder=dict(voxel_size=voxel_size, point_cloud_range=point_cloud_range),
    middle_encoder=dict(output_shape=[192, 288]),
    # backbone 32/64/128 (paper 64/128/256): a quarter of the FLOPs and parameters
    backbone=dict(out_channels=[32, 64, 128]),
    neck=dict(in_channels=[32, 64, 128], out_channels=[64, 64, 64]),
    bbox_head=dict(
        in_channels=192, feat_channels=192,
        anchor_generator=dict(ranges=[[0, -15.36, ground_z, 46.08, 15.36, ground_z]]
                              * len(_base_.anchor_sizes))),
    # 0.16 m pillars space anchors 0.32 m apart (paper 0.24 m): with the 0.5 / 0.35 thresholds
    # 40 % of beacons and 16 % of barriers had no anchor above min_pos_iou (0.12 m: 12 % / 0 %;
    # tuning seed 7, train split), so the small-object thresholds of mvxnet_rzdg.py: 3 % / 0 %
    train_cfg=dict(assigner=[
        dict(type='Max3DIoUAssigner', iou_calculator=dict(type='mmdet3d.BboxOverlapsNearest3D'),
             pos_iou_thr=0.35, neg_iou_thr=0.2, min_pos_iou=0.2, ignore_iof_thr=-1)]
        * len(_base_.anchor_sizes)))

# the pipelines' range filters follow the smaller grid
train_pipeline = [dict(step, point_cloud_range=point_cloud_range)
                  if step['type'] in ('PointsRangeFilter', 'ObjectRangeFilter') else step
                  for step in _base_.train_pipeline]
test_pipeline = [dict(step, point_cloud_range=point_cloud_range)
                 if step['type'] == 'PointsRangeFilter' else step
                 for step in _base_.test_pipeline]
# batch 4 (paper 48 in total), 2 loader workers for 2 cores
train_dataloader = dict(batch_size=4, num_workers=2, persistent_workers=True,
                        dataset=dict(dataset=dict(pipeline=train_pipeline)))
val_dataloader = dict(num_workers=1, dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader

# 3,600 iterations (paper 80 epochs of batch 48), the same one-cycle AdamW (beta1 0.95 -> 0.85
# -> 0.95: see _base_/schedules/pointpillars_rzdg.py). The learning benchmark's TrainBudgetHook
# shrinks the whole schedule to what fits its 60 min, so the recipe uses whatever budget the
# machine gives: the 2,400-iteration schedule took 47.8 min on an idle 2-core machine
# (1.0-1.4 s/iter) with the barrier AP still rising at its last validations, so the recipe is
# longer and the budget, not it, ends a run; a 3 s/iter machine fits ~1,150.
max_iters = 3600
lr = 1e-3
param_scheduler = [
    dict(type='CosineAnnealingLR', T_max=max_iters * 0.4, eta_min=lr * 10, begin=0,
         end=max_iters * 0.4, by_epoch=False),
    dict(type='CosineAnnealingLR', T_max=max_iters * 0.6, eta_min=lr * 1e-4,
         begin=max_iters * 0.4, end=max_iters, by_epoch=False),
    dict(type='CosineAnnealingMomentum', T_max=max_iters * 0.4, eta_min=0.85, begin=0,
         end=max_iters * 0.4, by_epoch=False),
    dict(type='CosineAnnealingMomentum', T_max=max_iters * 0.6, eta_min=0.95,
         begin=max_iters * 0.4, end=max_iters, by_epoch=False),
]
train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=max_iters,
                 val_interval=400)
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=20, log_metric_by_epoch=False),
    checkpoint=dict(type='CheckpointHook', interval=400, by_epoch=False, max_keep_ckpts=1,
                    save_last=True))
log_processor = dict(by_epoch=False)
