# DeepLabv3+ R50-D8 on RZDG-real (paper: 92.98 mIoU / 96.07 mAcc on val). mmseg's
# deeplabv3plus_r50-d8_4xb2-80k_cityscapes-512x1024 recipe (80k iterations, 512x1024 crops,
# whole-image inference) on the RZDG-real frames, 3 classes, nothing downloaded.
#   python tools/train.py configs/deeplabv3plus_rzdg_real.py
#   python tools/test.py configs/deeplabv3plus_rzdg_real.py \
#       work_dirs/deeplabv3plus_rzdg_real/iter_80000.pth
_base_ = [
    './_base_/models/deeplabv3plus_r50_d8_rzdg.py', './_base_/datasets/rzdg_seg_real.py',
    './_base_/schedules/seg_sgd_poly_80k.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
