# DeepLabv3+ R50-D8 on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# Model and SGD are deeplabv3plus_rzdg_sim.py's; only data size, batch and schedule change.
_base_ = ['./deeplabv3plus_rzdg_sim.py', './_base_/datasets/rzdg_seg_sim_cpu.py',
          './_base_/schedules/seg_cpu_iters.py']

model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
# 600 iterations (paper 80k): a dilated R50 step is ~4x SegFormer-B0's on CPU
max_iters = 600
train_cfg = dict(max_iters=max_iters, val_interval=200)
default_hooks = dict(checkpoint=dict(interval=200))
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=50),
    dict(type='PolyLR', eta_min=1e-4, power=0.9, by_epoch=False, begin=50, end=max_iters),
]
