"""KITTI-style detection evaluation on CPU (AP3D, APBEV, AP2D, AOS) for RZDG and KITTI classes.

Importing this package registers ``RZDGKittiMetric`` in ``mmdet3d.registry.METRICS``.
"""
from rzdg.evaluation.kitti_cpu import (KITTI_PROTOCOL, RZDG_PROTOCOL, EvalClassSpec,
                                       KittiProtocol, do_eval_cpu, eval_class_cpu,
                                       get_protocol, kitti_eval_cpu)
from rzdg.evaluation.rotated_iou import bev_overlap_cpu, box3d_overlap_cpu
from rzdg.evaluation.rzdg_metric import RZDGKittiMetric, instances_to_kitti_annos

__all__ = ['RZDGKittiMetric', 'kitti_eval_cpu', 'do_eval_cpu', 'eval_class_cpu',
           'KittiProtocol', 'EvalClassSpec', 'KITTI_PROTOCOL', 'RZDG_PROTOCOL', 'get_protocol',
           'bev_overlap_cpu', 'box3d_overlap_cpu', 'instances_to_kitti_annos']
