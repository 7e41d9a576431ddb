"""Segmenter overfit test: a reduced segmenter trained on two frames of the overfit fixture must
reproduce their masks (image / mask alignment, class order, ignore index end to end). Its own
file, so that pytest-xdist's per-file distribution runs it beside the PointPillars overfit."""
import pytest

from overfit_lib import (overfit_break, run_overfit, seg_overfit_frames, small_deeplab,
                         small_segmenter)

pytestmark = pytest.mark.slow      # minutes of training: `pytest -m "not slow"` skips it


# SegFormer-B0 at 320x180, 200 iterations, lr 6e-4 dropped 10x at 75 %, seed 0: mIoU 92.6 on the
# two frames (barrier IoU 90.6); 300 iterations at a constant rate gave 92.4 (barrier 90.2); the
# fresh clone of 2026-12-23: IoU beacon 87.3, barrier 90.5 (suite_times.json); with the recipe's
# OHEM loss (#21) 88.0 / 90.7 in 196 s (2026-12-24).
# RZDG_OVERFIT_BREAK=seg_zero_label (masks read with reduce_zero_label) must fail it: checked by
# hand on 2026-12-24, mIoU 11.5, pixel accuracy 32.9 %.
# The reduced DeepLabv3+ (ResNet-18, output stride 16, OHEM), one thread, 2026-12-24: the rate is
# the lever (SGD, IoU beacon / barrier at 600 iterations: lr 1e-2 0.0 / 53.7, 0.1 74.5 / 80.0,
# 0.4 81.2 / 85.7, 0.8 91.0 / 89.7; 1,000 at 0.1 72.4 / 80.2); 400 at 0.8: 90.6 / 88.3 in 154 s.
# Its seg_zero_label break, checked by hand (600 iterations at 0.8): IoU 0.0 / 0.0, mIoU 7.5.
@pytest.mark.parametrize('model,reducer,iters,lr', [
    ('segformer', small_segmenter, 200, 6e-4),
    ('deeplabv3plus', small_deeplab, 400, 0.8),
])
def test_segmenter_reproduces_its_masks(model, reducer, iters, lr, overfit_root, tmp_path,
                                       record_property):
    seg_overfit_frames(overfit_root)
    metrics = run_overfit(f'configs/{model}_rzdg_sim_cpu.py', overfit_root, tmp_path, iters,
                          reduce=reducer((320, 180), overfit_break()), lr=lr, decay_at=0.75)
    record_property('rzdg_measured', {k: round(float(metrics[k]), 2) for k in
                                      ('mIoU', 'IoU.road_beacon', 'IoU.barrier', 'train_s')
                                      if k in metrics})
    # #21's bar is per class: background alone reads ~99, so a mIoU bar passes weak objects
    assert metrics['IoU.road_beacon'] >= 85 and metrics['IoU.barrier'] >= 85, metrics
