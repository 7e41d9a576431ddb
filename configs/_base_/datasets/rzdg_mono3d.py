# RZDG-real, camera only (SMOKE): the 1838x1031 frames (RZDG-Sim: 1280x720, both 16:9) are
# affine-resized to 1280x720 (KITTI SMOKE: 1280x384 for 1242x375 frames).
dataset_type = 'RZDGDataset'
data_root = 'data/rzdg_real/'
class_names = ['road_beacon', 'barrier']
metainfo = dict(classes=class_names)
input_modality = dict(use_lidar=False, use_camera=True)
backend_args = None
img_scale = (1280, 720)

train_pipeline = [
    dict(type='LoadImageFromFileMono3D', backend_args=backend_args),
    dict(type='LoadAnnotations3D', with_bbox=True, with_label=True, with_attr_label=False,
         with_bbox_3d=True, with_label_3d=True, with_bbox_depth=True),
    dict(type='RandomFlip3D', flip_ratio_bev_horizontal=0.5),
    dict(type='RandomShiftScale', shift_scale=(0.2, 0.4), aug_prob=0.3),
    dict(type='AffineResize', img_scale=img_scale, down_ratio=4),
    dict(type='Pack3DDetInputs', keys=['img', 'gt_bboxes', 'gt_bboxes_labels', 'gt_bboxes_3d',
                                       'gt_labels_3d', 'centers_2d', 'depths']),
]
test_pipeline = [
    dict(type='LoadImageFromFileMono3D', backend_args=backend_args),
    dict(type='AffineResize', img_scale=img_scale, down_ratio=4),
    dict(type='Pack3DDetInputs', keys=['img']),
]

dataset_common = dict(type=dataset_type, data_root=data_root, data_prefix=dict(img=''),
                      modality=input_modality, load_type='fov_image_based', metainfo=metainfo,
                      box_type_3d='Camera', backend_args=backend_args)
train_dataloader = dict(
    batch_size=8, num_workers=4, persistent_workers=True,
    sampler=dict(type='DefaultSampler', shuffle=True),
    dataset=dict(dataset_common, ann_file='rzdg_infos_train.pkl', pipeline=train_pipeline,
                 test_mode=False))
val_dataloader = dict(
    batch_size=1, num_workers=2, persistent_workers=True, drop_last=False,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(dataset_common, ann_file='rzdg_infos_val.pkl', pipeline=test_pipeline,
                 test_mode=True))
test_dataloader = val_dataloader

val_evaluator = [
    dict(type='RZDGKittiMetric', data_root=data_root, ann_file='rzdg_infos_val.pkl',
         metric='bbox', default_cam_key='CAM0', backend_args=backend_args),
    dict(type='RZDGGeoMetric', data_root=data_root, ann_file='rzdg_infos_val.pkl'),
]
test_evaluator = val_evaluator

vis_backends = [dict(type='LocalVisBackend')]
visualizer = dict(type='Det3DLocalVisualizer', vis_backends=vis_backends, name='visualizer')
