"""Restricted unpickling of dataset info files (``rzdg_infos_*.pkl``, ``rzdg_dbinfos_*.pkl``).

A pickle can run any code when loaded, and an info file is often downloaded with a dataset.
Only builtins' data types and numpy's array / scalar / dtype reconstruction are allowed; any
other global is refused naming the file, unless ``RZDG_TRUST_INFO_FILES=1`` (files you trust).
"""
from __future__ import annotations

import io
import os
import pickle
from pathlib import Path

TRUST_ENV = 'RZDG_TRUST_INFO_FILES'

_BUILTINS = {'dict', 'list', 'tuple', 'set', 'frozenset', 'bytearray', 'bytes', 'str', 'int',
             'float', 'complex', 'bool', 'slice', 'range', 'NoneType'}
# numpy's own reduce functions for arrays, scalars and dtypes (numpy 2 and numpy 1 names)
_NUMPY = {'_reconstruct', 'scalar', 'ndarray', 'dtype', '_frombuffer'}
_NUMPY_MODULES = ('numpy', 'numpy._core.multiarray', 'numpy.core.multiarray',
                  'numpy._core.numeric', 'numpy.core.numeric')


class UnsafePickleError(pickle.UnpicklingError):
    """An info file holds an object outside the allowlist (loading it could run code)."""


def _allowed(module: str, name: str) -> bool:
    if module in ('builtins', '__builtin__'):   # protocol < 3 writes Python 2 names
        return name in _BUILTINS
    if module == '_codecs':
        return name == 'encode'   # bytes of protocol-2 pickles (mmengine.dump's default)
    if module in _NUMPY_MODULES:
        return name in _NUMPY
    if module == 'numpy.dtypes':
        return name.endswith('DType')
    return False


class RestrictedUnpickler(pickle.Unpickler):
    """``pickle.Unpickler`` that resolves only allowlisted globals."""

    def __init__(self, file, source: str = ''):
        super().__init__(file)
        self.source = f'{source}: ' if source else ''

    def find_class(self, module, name):
        if _allowed(module, name):
            return super().find_class(module, name)
        raise UnsafePickleError(
            f'{self.source}refusing to unpickle {module}.{name}; an info file may hold only '
            f'builtins and numpy data (loading other objects can run arbitrary code). If you '
            f'trust the file, set {TRUST_ENV}=1.')


def trusted() -> bool:
    return os.environ.get(TRUST_ENV) == '1'


def load_fileobj(f, source: str | None = None):
    """Unpickle an open binary file (restricted unless trusted)."""
    if trusted():
        return pickle.load(f)
    return RestrictedUnpickler(f, source or getattr(f, 'name', '')).load()


def load_pickle(path):
    """Unpickle the file at ``path`` (restricted unless trusted); errors name the file."""
    path = Path(path)
    with open(path, 'rb') as f:
        return load_fileobj(f, str(path))


def loads(data: bytes, source: str = '<bytes>'):
    return load_fileobj(io.BytesIO(data), source)


def load_info(path, backend_args=None):
    """``mmengine.load`` of an info file (any file backend, restricted by :mod:`rzdg.compat`),
    a refused object reported with the file's name."""
    import mmengine
    try:
        return mmengine.load(path, backend_args=backend_args)
    except UnsafePickleError as err:
        raise UnsafePickleError(f'{path}: {err}') from None
