# UperNet Swin-T on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# swin_rzdg_sim.py's model, optimizer and runtime bases with the CPU data base
# (_base_/datasets/rzdg_seg_sim_cpu.py: crop, test size, batch, workers) and a short schedule.
_base_ = [
    './_base_/models/upernet_swin_tiny_rzdg.py', './_base_/datasets/rzdg_seg_sim_cpu.py',
    './_base_/schedules/seg_adamw_poly_160k_swin.py', './_base_/seg_runtime.py'
]

# batches are padded to the training crop of the dataset base; the loss keeps the hardest pixels
# with SegFormer's CPU recipe's OHEM sampler (chosen there on tuning seed 7), so background, ~98 %
# of the pixels, does not outvote the objects
# UperNet's head is narrowed from 512 to 128 channels (auxiliary FCN 256 -> 64): its 3x3 convs
# at 1/4 resolution dominate a CPU step (batch 4, 2026-12-24 machine: 9.6 s at 512, 5.0 s at
# 256, 3.0 s at 128), so 45 min holds ~850 iterations instead of ~260; the Swin-T backbone is
# unchanged
model = dict(data_preprocessor=dict(size={{_base_.crop_size}}),
             decode_head=dict(channels=128,
                              sampler=dict(type='OHEMPixelSampler', thresh=0.7, min_kept=25000)),
             auxiliary_head=dict(channels=64))
# 1200 iterations (paper 160k), validation and a checkpoint every 300: TrainBudgetHook fits them
# to the 45-min budget
max_iters = 1200
train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=max_iters, val_interval=300)
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=20, log_metric_by_epoch=False),
    checkpoint=dict(type='CheckpointHook', by_epoch=False, interval=300, max_keep_ckpts=1,
                    save_last=True))
# lr 6e-5 x 4 for the short schedule (as SegFormer's CPU recipe), warm-up 100 iterations
optim_wrapper = dict(optimizer=dict(lr=2.4e-4))
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=100),
    dict(type='PolyLR', eta_min=0.0, power=1.0, by_epoch=False, begin=100, end=max_iters),
]
