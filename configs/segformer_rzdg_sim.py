# SegFormer MiT-B0 on RZDG-Sim (paper: 71.87 mIoU / 77.56 mAcc on val): the RZDG-real config
# (configs/segformer_rzdg_real.py) with the sim dataset base (data/rzdg_sim/, 1280x720 frames).
_base_ = [
    './_base_/models/segformer_mit_b0_rzdg.py', './_base_/datasets/rzdg_seg_sim.py',
    './_base_/schedules/seg_adamw_poly_160k_segformer.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
