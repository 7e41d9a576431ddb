# Runtime shared by the RZDG segmenters: mmseg's default runtime (default scope mmseg, local
# visualizer, iteration-based logging) plus the rzdg registrations (RZDGSegDataset).
_base_ = ['mmseg::_base_/default_runtime.py']

default_scope = 'mmseg'
custom_imports = dict(imports=['rzdg.openmmlab'], allow_failed_imports=False)
# model time per frame in every test (message hub scalar `test/inference_ms_per_frame`); before
# training, a refusal of norm layers frozen at scale 0 (rzdg/engine/frozen_norm_check.py)
custom_hooks = [dict(type='InferenceTimeHook'), dict(type='FrozenNormCheckHook')]
