# The paper's SMOKE schedule (= mmdet3d's KITTI SMOKE): batch 8, Adam lr 2.5e-4, 72 epochs,
# lr x0.1 at epoch 50.
max_epochs = 72
train_cfg = dict(type='EpochBasedTrainLoop', max_epochs=max_epochs, val_interval=5)
val_cfg = dict(type='ValLoop')
test_cfg = dict(type='TestLoop')
param_scheduler = [dict(type='MultiStepLR', begin=0, end=max_epochs, by_epoch=True,
                        milestones=[50], gamma=0.1)]
optim_wrapper = dict(type='OptimWrapper', optimizer=dict(type='Adam', lr=2.5e-4), clip_grad=None)
find_unused_parameters = True
auto_scale_lr = dict(enable=False, base_batch_size=8)
