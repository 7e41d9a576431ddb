# DeepLabv3+ R50-D8 on RZDG-Sim (paper: 83.52 mIoU / 89.21 mAcc on val): the RZDG-real config
# (configs/deeplabv3plus_rzdg_real.py) with the sim dataset base (data/rzdg_sim/, 1280x720 frames).
_base_ = [
    './_base_/models/deeplabv3plus_r50_d8_rzdg.py', './_base_/datasets/rzdg_seg_sim.py',
    './_base_/schedules/seg_sgd_poly_80k.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
