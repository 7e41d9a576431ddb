# SegFormer MiT-B0 on RZDG-real (paper: 87.99 mIoU / 91.66 mAcc on val). mmseg's segformer_mit-b0
# 160k recipe (AdamW, 10x head lr) with the cityscapes-style 512x1024 crops of the dataset base,
# 3 classes, nothing downloaded. mmseg's cityscapes variant crops 1024x1024 and infers with a
# sliding window; RZDG-Sim frames are only 720 high, so both datasets use 512x1024 crops and
# whole-image inference, as the other two segmenters.
#   python tools/train.py configs/segformer_rzdg_real.py
#   python tools/test.py configs/segformer_rzdg_real.py \
#       work_dirs/segformer_rzdg_real/iter_160000.pth
_base_ = [
    './_base_/models/segformer_mit_b0_rzdg.py', './_base_/datasets/rzdg_seg_real.py',
    './_base_/schedules/seg_adamw_poly_160k_segformer.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
