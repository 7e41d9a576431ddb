# The CPU PointPillars' weights (pointpillars_rzdg_sim_cpu.py) on the paper's 0..69.12 m BEV
# grid at test time, for geo-localization (tools/benchmark_learning.py's geo rows, tools/demo.py;
# README "Geo-localization"). The network is convolutional, so the trained weights run on a
# longer grid; the CPU recipe trains on 0..46.08 m to save steps, and a short drive sees many
# objects only beyond that: on tuning seed 7 (20 scenes) 72 of its 471 objects were never
# nearer than 46 m. There, from the shipped checkpoint, the best geo F1 per class (the sweep of
# configs/geoloc/default.py) rose from 0.864 / 0.679 (beacon / barrier, 46.08 m) to
# 0.876 / 0.708 at 69.12 m and stayed at 0.878 / 0.708 at 92.16 m, so the paper's range. On
# the second tuning seed, 11 (20 scenes; python tools/benchmark_learning.py --seed 11
# --allow-tuning-seed --data-only --out work_dirs/tuning), it changed nothing that matters:
# best F1 0.870 / 0.798 at 46.08 m, 0.867 / 0.794 at 69.12 m (mean over both seeds 0.803 ->
# 0.811); held out, seed 2026's val F1 rose 0.828 -> 0.841 and the demo's (seed 2027) fell
# 0.764 -> 0.727 (README, Results and Demo).
# KITTI AP is evaluated with the training grid (pointpillars_rzdg_sim_cpu.py), as trained.
_base_ = ['./pointpillars_rzdg_sim_cpu.py']

point_cloud_range = [0, -15.36, -3, 69.12, 15.36, 1]       # 432 x 192 pillars of 0.16 m
model = dict(
    data_preprocessor=dict(voxel_layer=dict(point_cloud_range=point_cloud_range,
                                            max_voxels=(18000, 30000))),
    voxel_encoder=dict(point_cloud_range=point_cloud_range),
    middle_encoder=dict(output_shape=[192, 432]),
    bbox_head=dict(anchor_generator=dict(
        ranges=[[0, -15.36, _base_.ground_z, 69.12, 15.36, _base_.ground_z]]
        * len(_base_.anchor_sizes))))
test_pipeline = [dict(step, point_cloud_range=point_cloud_range)
                 if step['type'] == 'PointsRangeFilter' else step
                 for step in _base_.test_pipeline]
val_dataloader = dict(dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader
