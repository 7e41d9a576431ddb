"""RZDG: roadwork-zone detection and geo-localization on the OpenMMLab stack.

``import rzdg`` (and its pure-numpy parts: readers, tracking, geo-localization, simulator) loads
neither torch nor mmdet3d. ``import rzdg.openmmlab``, which the configs' ``custom_imports`` name,
applies the compatibility layer and registers everything into the OpenMMLab registries.
"""
import importlib

__version__ = '0.1.0'

# Pinned stack (requirements/); check_stack() verifies it.
PINNED_VERSIONS = {
    'torch': '2.13.0', 'mmengine': '0.10.7', 'mmcv': '2.1.0', 'mmdet': '3.3.0',
    'mmdet3d': '1.4.0', 'mmseg': '1.2.2', 'numpy': '2.4.6', 'numba': '0.68.1',
    'spconv': '2.3.8',
}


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

