# Runtime shared by the RZDG detectors: mmdet3d's defaults plus the rzdg registrations
# (rzdg.openmmlab: compat layer, datasets, models, hooks, metrics).
_base_ = ['mmdet3d::_base_/default_runtime.py']

custom_imports = dict(imports=['rzdg.openmmlab'], allow_failed_imports=False)
# model time per frame in every test (message hub scalar `test/inference_ms_per_frame`); after
# each validation and test, RZDGGeoMetric's run as <work_dir>/geo/<iter_N | test>/ objects.geojson,
# map.png and the WZDx 4.2 feeds (rzdg/engine/geo_output_hook.py); before training, a refusal of
# norm layers frozen at scale 0 (rzdg/engine/frozen_norm_check.py)
custom_hooks = [dict(type='InferenceTimeHook'), dict(type='GeoOutputHook'),
                dict(type='FrozenNormCheckHook')]
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=10),
    checkpoint=dict(type='CheckpointHook', interval=1, max_keep_ckpts=3))
# nccl on GPUs; tools/train.py switches to gloo where CUDA is unavailable
env_cfg = dict(dist_cfg=dict(backend='nccl'))
