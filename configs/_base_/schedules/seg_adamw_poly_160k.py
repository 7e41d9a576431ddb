# Transformer-segmenter schedule shared by Swin and SegFormer, as in mmseg's swin-tiny upernet and
# segformer_mit-b0 recipes: AdamW lr 6e-5, betas (0.9, 0.999), weight decay 0.01 (none on norm
# layers); linear warm-up from lr x 1e-6 over 1500 iterations, then poly decay (power 1.0) to 0 at
# 160k iterations (mmseg::_base_/schedules/schedule_160k.py: validation and checkpoint every 16k).
_base_ = ['mmseg::_base_/schedules/schedule_160k.py']

optim_wrapper = dict(
    _delete_=True,
    type='OptimWrapper',
    optimizer=dict(type='AdamW', lr=6e-5, betas=(0.9, 0.999), weight_decay=0.01),
    paramwise_cfg=dict(custom_keys=dict(norm=dict(decay_mult=0.))))
# the base's top-level SGD ``optimizer`` entry, kept equal to the optimizer actually built
optimizer = dict(optim_wrapper['optimizer'], _delete_=True)
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-6, by_epoch=False, begin=0, end=1500),
    dict(type='PolyLR', eta_min=0.0, power=1.0, by_epoch=False, begin=1500, end=160000),
]
