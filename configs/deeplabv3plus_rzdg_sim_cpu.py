# DeepLabv3+ R50-D8 on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# deeplabv3plus_rzdg_sim.py's model, optimizer and runtime bases with the CPU data base
# (_base_/datasets/rzdg_seg_sim_cpu.py: crop, test size, batch, workers) and a short schedule.
_base_ = [
    './_base_/models/deeplabv3plus_r50_d8_rzdg.py', './_base_/datasets/rzdg_seg_sim_cpu.py',
    './_base_/schedules/seg_sgd_poly_80k.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base; the loss keeps the hardest pixels
# with SegFormer's CPU recipe's OHEM sampler (chosen there on tuning seed 7; mmseg ships the same
# for DeepLabv3+ on cityscapes), so background, ~98 % of the pixels, does not outvote the objects.
# Output stride 16 (DeepLabv3+'s training setting; ASPP rates 6 / 12 / 18) instead of mmseg's 8:
# an output-stride-8 step cost 10.9 s at batch 4 here (SegFormer-B0 0.86 s), so 45 min would buy
# ~220 iterations
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}),
             backbone=dict(strides=(1, 2, 2, 1), dilations=(1, 1, 1, 2)),
             decode_head=dict(dilations=(1, 6, 12, 18),
                              sampler=dict(type='OHEMPixelSampler', thresh=0.7, min_kept=25000)))
# 800 iterations (paper 80k) that TrainBudgetHook fits to the 45-min budget (3.75 s per step at
# batch 4 on the machine of 2026-12-24), validation and a checkpoint every 200
max_iters = 800
train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=max_iters, val_interval=200)
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=20, log_metric_by_epoch=False),
    checkpoint=dict(type='CheckpointHook', by_epoch=False, interval=200, max_keep_ckpts=1,
                    save_last=True))
# warm-up 50, poly 0.9
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=50),
    dict(type='PolyLR', eta_min=1e-4, power=0.9, by_epoch=False, begin=50, end=max_iters),
]
