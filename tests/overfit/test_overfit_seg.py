"""Segmenter overfit test: a reduced segmenter trained on two frames of the overfit fixture must
reproduce their masks (image / mask alignment, class order, ignore index end to end). Its own
file, so that pytest-xdist's per-file distribution runs it beside the PointPillars overfit."""
import pytest

from overfit_lib import overfit_break, run_overfit, seg_overfit_frames, small_segmenter

pytestmark = pytest.mark.slow      # minutes of training: `pytest -m "not slow"` skips it


# SegFormer-B0 at 320x180, 200 iterations, lr 6e-4 dropped 10x at 75 %, seed 0: mIoU 92.6 on the
# two frames (barrier IoU 90.6); 300 iterations at a constant rate gave 92.4 (barrier 90.2); the
# fresh clone of 2026-12-23: IoU beacon 87.3, barrier 90.5 (suite_times.json).
# RZDG_OVERFIT_BREAK=seg_zero_label (masks read with reduce_zero_label) must fail it.
@pytest.mark.parametrize('model,iters,lr', [('segformer', 200, 6e-4)])
def test_segmenter_reproduces_its_masks(model, iters, lr, overfit_root, tmp_path,
                                       record_property):
    seg_overfit_frames(overfit_root)
    metrics = run_overfit(f'configs/{model}_rzdg_sim_cpu.py', overfit_root, tmp_path, iters,
                          reduce=small_segmenter((320, 180), overfit_break()), lr=lr,
                          decay_at=0.75)
    record_property('rzdg_measured', {k: round(float(metrics[k]), 2) for k in
                                      ('mIoU', 'IoU.road_beacon', 'IoU.barrier', 'train_s')
                                      if k in metrics})
    # #21's bar is per class: background alone reads ~99, so a mIoU bar passes weak objects
    assert metrics['IoU.road_beacon'] >= 85 and metrics['IoU.barrier'] >= 85, metrics
