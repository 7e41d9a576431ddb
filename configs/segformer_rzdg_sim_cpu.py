# SegFormer MiT-B0 on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# Model and optimizer are segformer_rzdg_sim.py's; only data size, batch and schedule change.
_base_ = ['./segformer_rzdg_sim.py', './_base_/datasets/rzdg_seg_sim_cpu.py',
          './_base_/schedules/seg_cpu_iters.py']

model = dict(data_preprocessor=dict(size={{_base_.crop_size}}))
# lr 6e-5 x 4 (paper: 6e-5 for 8 images, 160k iterations): 1,200 iterations need a larger step
optim_wrapper = dict(optimizer=dict(lr=2.4e-4))
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=100),
    dict(type='PolyLR', eta_min=0.0, power=1.0, by_epoch=False, begin=100, end=1200),
]
