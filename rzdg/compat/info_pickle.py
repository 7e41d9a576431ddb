"""Dataset info files (``*.pkl``) through the restricted unpickler of
:mod:`rzdg.utils.safe_pickle`, wherever mmengine loads them: ``BaseDataset.load_data_list``
(``RZDGDataset``), mmdet3d's ``DataBaseSampler`` (GT database) and the metrics'
``mmengine.load(ann_file)``. ``RZDG_TRUST_INFO_FILES=1`` restores plain pickle.
"""
from __future__ import annotations


def patch_info_loading():
    """Register a restricted handler for mmengine's ``pkl`` / ``pickle`` formats (loading
    only; dumping stays mmengine's)."""
    from mmengine.fileio import register_handler
    from mmengine.fileio.handlers import PickleHandler

    from rzdg.utils.safe_pickle import load_fileobj

    @register_handler(['pkl', 'pickle'])
    class RestrictedPickleHandler(PickleHandler):
        """mmengine's pickle handler whose loads allow only builtins and numpy data."""

        def load_from_fileobj(self, file, **kwargs):
            if kwargs:
                raise TypeError(f'unsupported pickle load options {sorted(kwargs)}')
            return load_fileobj(file)
