"""mmseg's IoUMetric that also returns per-class IoU and Acc (``IoU.<class>``, ``Acc.<class>``).

mmseg logs the per-class table but returns only aAcc / mIoU / mAcc, so per-class values never
reach mmengine's scalars or the learning benchmark's Table III.
"""
from __future__ import annotations

import numpy as np
from mmseg.evaluation import IoUMetric
from mmseg.registry import METRICS


@METRICS.register_module()
class RZDGIoUMetric(IoUMetric):
    """IoUMetric plus per-class IoU / Acc in percent (NaN for a class absent from pred and GT)."""

    def compute_metrics(self, results: list) -> dict[str, float]:
        metrics = super().compute_metrics(results)
        if self.format_only:
            return metrics
        areas = [sum(column) for column in zip(*results)]
        per_class = self.total_area_to_metrics(*areas, ['mIoU'], self.nan_to_num, self.beta)
        for name, iou, acc in zip(self.dataset_meta['classes'], per_class['IoU'],
                                  per_class['Acc']):
            metrics[f'IoU.{name}'] = float(np.round(float(iou) * 100, 2))
            metrics[f'Acc.{name}'] = float(np.round(float(acc) * 100, 2))
        return metrics
