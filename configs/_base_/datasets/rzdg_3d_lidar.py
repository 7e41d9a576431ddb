# RZDG-real, LiDAR only (PointPillars). Infos from tools/create_data.py.
dataset_type = 'RZDGDataset'
data_root = 'data/rzdg_real/'
class_names = ['road_beacon', 'barrier']
metainfo = dict(classes=class_names)
# x forward 0..69.12 m, y +-39.36 m: a multiple of the 0.12 m pillar grid and of the backbone's
# stride 8; the paper labels objects up to 100 m, beyond ~70 m they get too few LiDAR points.
point_cloud_range = [0, -39.36, -3, 69.12, 39.36, 1]
input_modality = dict(use_lidar=True, use_camera=False)
backend_args = None

db_sampler = dict(
    data_root=data_root,
    info_path=data_root + 'rzdg_dbinfos_train.pkl',
    rate=1.0,
    prepare=dict(filter_by_difficulty=[-1],
                 filter_by_min_points=dict(road_beacon=5, barrier=5)),
    classes=class_names,
    # real frames hold 2.68 beacons / 6.51 barriers on average (paper): sample up to ~2x that
    sample_groups=dict(road_beacon=6, barrier=12),
    points_loader=dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=4, use_dim=4,
                       backend_args=backend_args),
    backend_args=backend_args)

train_pipeline = [
    dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=4, use_dim=4,
         backend_args=backend_args),
    dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True),
    dict(type='ObjectSample', db_sampler=db_sampler),
    dict(type='RandomFlip3D', flip_ratio_bev_horizontal=0.5),
    dict(type='GlobalRotScaleTrans', rot_range=[-0.78539816, 0.78539816],
         scale_ratio_range=[0.95, 1.05]),
    dict(type='PointsRangeFilter', point_cloud_range=point_cloud_range),
    dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range),
    dict(type='PointShuffle'),
    dict(type='Pack3DDetInputs', keys=['points', 'gt_bboxes_3d', 'gt_labels_3d']),
]
test_pipeline = [
    dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=4, use_dim=4,
         backend_args=backend_args),
    dict(type='PointsRangeFilter', point_cloud_range=point_cloud_range),
    dict(type='Pack3DDetInputs', keys=['points']),
]

dataset_common = dict(type=dataset_type, data_root=data_root, data_prefix=dict(pts='', img=''),
                modality=input_modality, metainfo=metainfo, box_type_3d='LiDAR',
                backend_args=backend_args)
train_dataloader = dict(
    batch_size=6, num_workers=4, persistent_workers=True,
    sampler=dict(type='DefaultSampler', shuffle=True),
    dataset=dict(type='RepeatDataset', times=2, dataset=dict(
        dataset_common, ann_file='rzdg_infos_train.pkl', pipeline=train_pipeline, test_mode=False)))
val_dataloader = dict(
    batch_size=1, num_workers=1, persistent_workers=True, drop_last=False,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(dataset_common, ann_file='rzdg_infos_val.pkl', pipeline=test_pipeline,
                 test_mode=True))
test_dataloader = val_dataloader

# AP3D / APBEV at IoU 0.5 (CPU KITTI evaluation) and geo-localization P/R/F1 at 1 m
val_evaluator = [
    dict(type='RZDGKittiMetric', data_root=data_root, ann_file='rzdg_infos_val.pkl',
         metric='bbox', backend_args=backend_args),
    dict(type='RZDGGeoMetric', data_root=data_root, ann_file='rzdg_infos_val.pkl'),
]
test_evaluator = val_evaluator

vis_backends = [dict(type='LocalVisBackend')]
visualizer = dict(type='Det3DLocalVisualizer', vis_backends=vis_backends, name='visualizer')
