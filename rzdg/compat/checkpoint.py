"""Checkpoint loading for mmengine 0.10.7 on torch >= 2.6.

torch 2.6 made ``torch.load(weights_only=True)`` the default, and mmengine 0.10.7 stores objects
(``HistoryBuffer``, numpy arrays and scalars) that the safe unpickler rejects, so resume,
``load_from`` and testing a checkpoint all fail. We keep torch's safe loader and allow exactly the
types mmengine writes. A checkpoint that needs anything else (arbitrary code on unpickling) is
refused unless the user opts in with ``RZDG_TRUST_CHECKPOINTS=1`` for files they trust.
"""
from __future__ import annotations

import os
import os.path as osp

TRUST_ENV = 'RZDG_TRUST_CHECKPOINTS'
# statistics every HistoryBuffer registers (mmengine/logging/history_buffer.py)
_BUILTIN_STATISTICS = {'min', 'max', 'mean', 'current'}


def _safe_globals() -> list:
    import numpy as np
    from mmengine.logging.history_buffer import HistoryBuffer

    dtype_classes = [getattr(np.dtypes, name) for name in dir(np.dtypes)
                     if name.endswith('DType') and isinstance(getattr(np.dtypes, name), type)]
    return [HistoryBuffer, np._core.multiarray._reconstruct, np._core.multiarray.scalar,
            np.ndarray, np.dtype, *dtype_classes,
            (_history_buffer_getattr, 'builtins.getattr')]


def _history_buffer_getattr(obj, name: str):
    """Stand-in for ``getattr`` while unpickling: HistoryBuffer pickles its statistics methods
    as ``getattr(HistoryBuffer, 'mean')``; nothing else may use getattr (it reaches anything)."""
    import pickle

    from mmengine.logging.history_buffer import HistoryBuffer
    allowed = _BUILTIN_STATISTICS | set(HistoryBuffer._statistics_methods)
    if obj is HistoryBuffer and name in allowed:
        return getattr(obj, name)
    raise pickle.UnpicklingError(f'getattr({type(obj).__name__}, {name!r}) is not allowed')


def load_checkpoint_file(filename, map_location=None):
    """torch.load with the weights-only unpickler plus mmengine's own types."""
    import pickle

    import torch

    filename = osp.expanduser(filename)
    if not osp.isfile(filename):
        raise FileNotFoundError(f'{filename} can not be found.')
    if os.environ.get(TRUST_ENV) == '1':
        return torch.load(filename, map_location=map_location, weights_only=False)
    try:
        with torch.serialization.safe_globals(_safe_globals()):
            return torch.load(filename, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as err:
        raise RuntimeError(
            f'{filename}: the checkpoint holds objects outside the weights-only allowlist '
            f'({err}). Loading it runs arbitrary code; if you trust the file, set '
            f'{TRUST_ENV}=1.') from err


def patch_checkpoint_loading():
    """Route mmengine's local-file checkpoint scheme (resume, load_from, test) through
    :func:`load_checkpoint_file`."""
    from mmengine.runner.checkpoint import CheckpointLoader

    CheckpointLoader.register_scheme(prefixes='', force=True)(load_checkpoint_file)
