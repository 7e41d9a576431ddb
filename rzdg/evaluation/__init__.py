"""KITTI-style detection evaluation on CPU (AP3D, APBEV, AP2D, AOS) for RZDG and KITTI classes,
and the detection-error analysis (:mod:`rzdg.evaluation.detection_errors`, pure numpy).

The names below load on first use (PEP 562), so the pure-numpy modules of this package import
without mmdet3d; ``rzdg.openmmlab`` imports ``rzdg_metric``, which registers ``RZDGKittiMetric``
in ``mmdet3d.registry.METRICS``.
"""
from importlib import import_module

_EXPORTS = {
    'rzdg.evaluation.kitti_cpu': ('KITTI_PROTOCOL', 'RZDG_PROTOCOL', 'EvalClassSpec',
                                  'KittiProtocol', 'do_eval_cpu', 'eval_class_cpu',
                                  'get_protocol', 'kitti_eval_cpu'),
    'rzdg.evaluation.rotated_iou': ('bev_overlap_cpu', 'box3d_overlap_cpu'),
    'rzdg.evaluation.rzdg_metric': ('RZDGKittiMetric', 'instances_to_kitti_annos'),
}
_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_MODULE_OF)


def __getattr__(name):
    if name not in _MODULE_OF:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    return getattr(import_module(_MODULE_OF[name]), name)
