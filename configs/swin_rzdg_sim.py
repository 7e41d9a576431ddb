# UperNet Swin-T on RZDG-Sim (paper: 83.98 mIoU / 88.54 mAcc on val): the RZDG-real config
# (configs/swin_rzdg_real.py) with the sim dataset base (data/rzdg_sim/, 1280x720 frames).
_base_ = [
    './_base_/models/upernet_swin_tiny_rzdg.py', './_base_/datasets/rzdg_seg_sim.py',
    './_base_/schedules/seg_adamw_poly_160k_swin.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
