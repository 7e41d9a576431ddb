# SMOKE (DLA-34) on RZDG-Sim, sized for 2 CPU cores (tools/benchmark_learning.py).
# Model, losses and Adam are smoke_rzdg_sim.py's; only image size, batch and schedule change.
_base_ = ['./smoke_rzdg_sim.py']

# 640x360 input (paper 1280x720): a 4x cheaper DLA-34 step; the heat map is 160x90
img_scale = (640, 360)
train_pipeline = [dict(step, img_scale=img_scale) if step['type'] == 'AffineResize' else step
                  for step in _base_.train_pipeline]
test_pipeline = [dict(step, img_scale=img_scale) if step['type'] == 'AffineResize' else step
                 for step in _base_.test_pipeline]
# the DLA neck's deformable convolutions (mmdet3d's DLANeck default, DCNv2) as plain 3x3 convs:
# mmcv's CPU DCNv2 runs on one thread and made a training step at batch 4 cost 67.3 s instead of
# 4.5 s (tools/benchmark_cpu_step.py on seed 2026's data, with and without this line; the latter
# in benchmarks/results/cpu_step.json), i.e. ~50 iterations in the 60-min budget; the paper's
# GPU recipe keeps them
model = dict(neck=dict(use_dcn=False))
# batch 4 (paper 8), 2 loader workers for 2 cores
train_dataloader = dict(batch_size=4, num_workers=2, dataset=dict(pipeline=train_pipeline))
val_dataloader = dict(num_workers=1, dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader
# 1,200 iterations (paper 72 epochs), lr x0.1 at 5/6 as the paper's 60/72 epochs; lr 2.5e-4 x 2
# for the shorter run
max_iters = 1200
train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=max_iters,
                 val_interval=400)
optim_wrapper = dict(optimizer=dict(lr=5e-4))
# a list replaces the base's schedulers (no _delete_: mmengine would pass it on to the scheduler)
param_scheduler = [dict(type='MultiStepLR', by_epoch=False, begin=0,
                        end=max_iters, milestones=[1000], gamma=0.1)]
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=20, log_metric_by_epoch=False),
    checkpoint=dict(type='CheckpointHook', interval=400, by_epoch=False, max_keep_ckpts=1,
                    save_last=True))
log_processor = dict(by_epoch=False)
