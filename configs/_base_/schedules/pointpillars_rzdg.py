# The paper's PointPillars schedule: batch 48 in total, lr 1e-3, 80 epochs; mmdet3d's cyclic
# AdamW policy (KITTI PointPillars), one-cycle over the 80 epochs.
_base_ = ['mmdet3d::_base_/schedules/cyclic-40e.py']

lr = 1e-3
epoch_num = 80
optim_wrapper = dict(optimizer=dict(lr=lr), clip_grad=dict(max_norm=35, norm_type=2))
# AdamW's beta1 (0.95) dips to 0.85 and returns to 0.95, as mmdet3d 0.x's cyclic momentum policy
# did with target_ratio=(0.85 / 0.95, 1): ratios of the base value. mmdet3d 1.x's port kept the
# ratios as absolute eta_min (0.895, then 1.0; open issue #3115), which ends beta1 at 1.0 so
# Adam's first moment stops taking gradients while the learning rate anneals.
param_scheduler = [
    dict(type='CosineAnnealingLR', T_max=epoch_num * 0.4, eta_min=lr * 10, begin=0,
         end=epoch_num * 0.4, by_epoch=True, convert_to_iter_based=True),
    dict(type='CosineAnnealingLR', T_max=epoch_num * 0.6, eta_min=lr * 1e-4,
         begin=epoch_num * 0.4, end=epoch_num, by_epoch=True, convert_to_iter_based=True),
    dict(type='CosineAnnealingMomentum', T_max=epoch_num * 0.4, eta_min=0.85, begin=0,
         end=epoch_num * 0.4, by_epoch=True, convert_to_iter_based=True),
    dict(type='CosineAnnealingMomentum', T_max=epoch_num * 0.6, eta_min=0.95,
         begin=epoch_num * 0.4, end=epoch_num, by_epoch=True, convert_to_iter_based=True),
]
# RepeatDataset(times=2) in the dataset: 40 loop epochs are 80 data epochs
train_cfg = dict(by_epoch=True, max_epochs=epoch_num // 2, val_interval=2)
# 2 GPUs x 24 = 48 (the paper); per-GPU batch in train_dataloader
auto_scale_lr = dict(enable=False, base_batch_size=48)
