# RZDG-real camera segmentation: 859 annotated frames, 687 train / 172 val (paper), masks
# 0 background, 1 road_beacon, 2 barrier, 255 ignore (docs/dataset_format.md).
# The recipe is mmseg's cityscapes one (mmseg::_base_/datasets/cityscapes.py) with the RZDG-real
# frame size in place of cityscapes' 2048x1024: train images are resized from their native size by a
# random factor in [0.5, 2.0], cropped to 512x1024, flipped and photometrically distorted; val/test
# images are evaluated at native size.
dataset_type = 'RZDGSegDataset'
data_root = 'data/rzdg_real/'
# (w, h): the RZDG-real camera frame, 1838x1031 (paper). Like cityscapes' scale=(2048, 1024), the
# native frame size, so a resize ratio of 1.0 keeps the image as recorded.
img_scale = (1838, 1031)
# (h, w): cityscapes' 512x1024 crop, about half of an RZDG-real frame per side (cityscapes crops
# exactly half of its frames); it also fits the 1280x720 RZDG-sim frames at ratio 1.0, so every
# segmenter trains on the same crop on both datasets.
crop_size = (512, 1024)

train_pipeline = [
    dict(type='LoadImageFromFile'),
    dict(type='LoadAnnotations'),
    dict(type='RandomResize', scale=img_scale, ratio_range=(0.5, 2.0), keep_ratio=True),
    dict(type='RandomCrop', crop_size=crop_size, cat_max_ratio=0.75),
    dict(type='RandomFlip', prob=0.5),
    dict(type='PhotoMetricDistortion'),
    dict(type='PackSegInputs'),
]
test_pipeline = [
    dict(type='LoadImageFromFile'),
    dict(type='Resize', scale=img_scale, keep_ratio=True),
    # masks are loaded after the resize: metrics compare with the mask at its original size
    dict(type='LoadAnnotations'),
    dict(type='PackSegInputs'),
]
# same folders for both splits; the ImageSets list decides which frames a split has
data_prefix = dict(img_path='training/image_0', seg_map_path='training/mask_0')
train_dataloader = dict(
    batch_size=2,  # per GPU, as mmseg's cityscapes recipes
    num_workers=2,
    persistent_workers=True,
    sampler=dict(type='InfiniteSampler', shuffle=True),
    dataset=dict(type=dataset_type, data_root=data_root, ann_file='ImageSets/seg_train.txt',
                 data_prefix=data_prefix, pipeline=train_pipeline))
val_dataloader = dict(
    batch_size=1,
    num_workers=2,
    persistent_workers=True,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(type=dataset_type, data_root=data_root, ann_file='ImageSets/seg_val.txt',
                 data_prefix=data_prefix, pipeline=test_pipeline))
test_dataloader = val_dataloader  # the paper reports on the val split (no separate test split)

# per-class IoU and Acc plus aAcc / mIoU / mAcc, the numbers of the paper's segmentation table
val_evaluator = dict(type='RZDGIoUMetric', iou_metrics=['mIoU'])  # + per-class IoU / Acc
test_evaluator = val_evaluator
