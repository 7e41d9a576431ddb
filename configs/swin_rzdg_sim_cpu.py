# UperNet Swin-T on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# Model and AdamW are swin_rzdg_sim.py's; only data size, batch and schedule change.
_base_ = ['./swin_rzdg_sim.py', './_base_/datasets/rzdg_seg_sim_cpu.py',
          './_base_/schedules/seg_cpu_iters.py']

model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
# 400 iterations (paper 160k) at lr 6e-5 x 4: UperNet's 512-channel head dominates a CPU step
max_iters = 400
train_cfg = dict(max_iters=max_iters, val_interval=200)
default_hooks = dict(checkpoint=dict(interval=200))
optim_wrapper = dict(optimizer=dict(lr=2.4e-4))
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=50),
    dict(type='PolyLR', eta_min=0.0, power=1.0, by_epoch=False, begin=50, end=max_iters),
]
