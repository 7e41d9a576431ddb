# UperNet Swin-T on RZDG-real (paper: 91.44 mIoU / 95.02 mAcc on val). mmseg's
# swin-tiny-patch4-window7-in1k-pre_upernet_8xb2-160k recipe (AdamW, 160k iterations, whole-image
# inference) with the cityscapes-style 512x1024 crops of the dataset base, 3 classes, nothing
# downloaded.
#   python tools/train.py configs/swin_rzdg_real.py
#   python tools/test.py configs/swin_rzdg_real.py work_dirs/swin_rzdg_real/iter_160000.pth
_base_ = [
    './_base_/models/upernet_swin_tiny_rzdg.py', './_base_/datasets/rzdg_seg_real.py',
    './_base_/schedules/seg_adamw_poly_160k_swin.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
