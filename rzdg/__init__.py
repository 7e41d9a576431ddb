"""RZDG: roadwork-zone detection and geo-localization on the OpenMMLab stack.

``import rzdg`` applies the compatibility layer (:mod:`rzdg.compat`) and registers every dataset,
transform, model, hook and metric into the OpenMMLab registries. Where the OpenMMLab stack is not
installed at all, the pure-numpy parts (readers, tracking, geo-localization, simulator) still work.
"""
import importlib
import importlib.util

__version__ = '0.1.0'

# Pinned stack (requirements/); check_stack() verifies it.
PINNED_VERSIONS = {
    'torch': '2.13.0', 'mmengine': '0.10.7', 'mmcv': '2.1.0', 'mmdet': '3.3.0',
    'mmdet3d': '1.4.0', 'mmseg': '1.2.2', 'numpy': '2.4.6', 'numba': '0.68.1',
    'spconv': '2.3.8',
}

# Modules whose import registers something; each registers itself at import time.
_REGISTERING_MODULES = (
    'rzdg.datasets.rzdg_dataset',       # RZDGDataset (mmdet3d)
    'rzdg.datasets.rzdg_seg_dataset',   # RZDGSegDataset (mmseg)
    'rzdg.evaluation',                  # RZDGKittiMetric (mmdet3d)
    'rzdg.evaluation.geo_metric',       # RZDGGeoMetric (mmdet3d)
    'rzdg.evaluation.seg_metric',       # RZDGIoUMetric (mmseg)
    'rzdg.tracking',                    # tracker (mmengine)
    'rzdg.engine',                      # InferenceTimeHook, TrainBudgetHook (mmengine)
    'rzdg.models',                      # FlatBNPillarFeatureNet (mmdet3d)
)


def _register_openmmlab():
    if importlib.util.find_spec('mmdet3d') is None:
        return False
    from rzdg import compat
    compat.apply_all()
    for name in _REGISTERING_MODULES:
        importlib.import_module(name)
    return True


def check_stack(verbose: bool = True) -> dict:
    """Versions of the installed stack; raises if one differs from its pin."""
    found = {}
    for name, pinned in PINNED_VERSIONS.items():
        module = importlib.import_module(name)
        found[name] = getattr(module, '__version__', 'unknown').split('+')[0]
    wrong = {k: (v, PINNED_VERSIONS[k]) for k, v in found.items() if v != PINNED_VERSIONS[k]}
    if verbose:
        print('RZDG stack: ' + ', '.join(f'{k} {v}' for k, v in found.items()))
    if wrong:
        raise RuntimeError('installed versions differ from the pins (installed, pinned): '
                           f'{wrong}; run `make setup`')
    import mmcv.ops  # noqa: F401  (fails when mmcv was built without its C++ ops)
    return found


OPENMMLAB_REGISTERED = _register_openmmlab()
