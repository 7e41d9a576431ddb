# The paper's MVXNet schedule: batch 2, lr 1e-4, 40 epochs; mmdet3d's cosine AdamW policy.
_base_ = ['mmdet3d::_base_/schedules/cosine.py']

optim_wrapper = dict(optimizer=dict(lr=1e-4))
param_scheduler = [
    dict(type='LinearLR', start_factor=0.1, by_epoch=False, begin=0, end=1000),
    dict(type='CosineAnnealingLR', begin=0, T_max=40, end=40, by_epoch=True, eta_min=1e-6),
]
train_cfg = dict(type='EpochBasedTrainLoop', max_epochs=40, val_interval=2)
auto_scale_lr = dict(enable=False, base_batch_size=2)
