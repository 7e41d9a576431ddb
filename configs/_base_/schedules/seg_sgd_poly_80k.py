# DeepLabv3+ schedule: mmseg's 80k-iteration schedule (mmseg::_base_/schedules/schedule_80k.py,
# used by its deeplabv3plus_r50-d8 cityscapes recipe) unchanged: SGD lr 0.01, momentum 0.9,
# weight decay 5e-4; poly decay (power 0.9) to 1e-4 over 80k iterations; validation and
# checkpoint every 8k.
_base_ = ['mmseg::_base_/schedules/schedule_80k.py']

# mmseg tuned lr 0.01 for 4 GPUs x 2 images; --auto-scale-lr rescales it to the batch
# actually used
auto_scale_lr = dict(enable=False, base_batch_size=8)
