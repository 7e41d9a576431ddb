# DeepLabv3+ R50-D8 on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# Model and optimizer are deeplabv3plus_rzdg_sim.py's; only data size, batch and schedule change.
_base_ = ['./deeplabv3plus_rzdg_sim.py']

crop_size = (256, 512)    # a quarter of the paper's 512x1024 crop area; resize 0.5-2.0 as mmseg's
test_scale = (640, 360)   # evaluate at half the native frame (masks are scored at native size)
train_pipeline = [dict(step, crop_size=crop_size) if step['type'] == 'RandomCrop' else step
                  for step in _base_.train_pipeline]
test_pipeline = [dict(step, scale=test_scale) if step['type'] == 'Resize' else step
                 for step in _base_.test_pipeline]
model = dict(data_preprocessor=dict(size=crop_size))
# batch 4 (paper 2 per GPU x 4-8 GPUs), 2 loader workers for 2 cores
train_dataloader = dict(batch_size=4, num_workers=2, dataset=dict(pipeline=train_pipeline))
val_dataloader = dict(num_workers=1, dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader
# 600 iterations (paper 80k), validation and a checkpoint every 200
max_iters = 600
train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=max_iters, val_interval=200)
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=20, log_metric_by_epoch=False),
    checkpoint=dict(type='CheckpointHook', by_epoch=False, interval=200, max_keep_ckpts=1,
                    save_last=True))
# a dilated R50 step is ~4x SegFormer-B0's on CPU: 600 iterations, warm-up 50, poly 0.9
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=50),
    dict(type='PolyLR', eta_min=1e-4, power=0.9, by_epoch=False, begin=50, end=max_iters),
]
