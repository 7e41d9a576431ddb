"""SegFormer's overfit test (#21): SegFormer-B0 (the CPU recipe's model and OHEM loss, at 320x180)
trained on two frames of the overfit fixture must reproduce their masks (image / mask
alignment, class order, ignore index end to end).

It must fail when a convention breaks. To see it once by hand, train on masks read with
reduce_zero_label flipped on (the evaluation keeps the true ones):

    RZDG_OVERFIT_BREAK=seg_zero_label pytest tests/overfit/test_overfit_segformer.py    # must fail

(checked by hand on 2026-12-24: mIoU 11.5, pixel accuracy 32.9 %)
"""
import pytest

from overfit_lib import segmenter_overfit, small_segmenter

# minutes of training: `pytest -m "not slow"` skips it; expected_s (a recent `make test`'s
# training seconds) orders the slow files longest first (tests/conftest.py)
pytestmark = pytest.mark.slow(expected_s=80)

# SegFormer-B0 at 320x180, 200 iterations, lr 6e-4 dropped 10x at 75 %, seed 0: mIoU 92.6 on the
# two frames (barrier IoU 90.6); 300 iterations at a constant rate gave 92.4 (barrier 90.2); the
# fresh clone of 2026-12-23: IoU beacon 87.3, barrier 90.5 (suite_times.json); with the recipe's
# OHEM loss (#21) 88.0 / 90.7 in 196 s (2026-12-24).
ITERS, LR = 200, 6e-4


def test_segformer_reproduces_its_masks(overfit_root, tmp_path, record_property):
    metrics = segmenter_overfit('configs/segformer_rzdg_sim_cpu.py', small_segmenter,
                                overfit_root, tmp_path, ITERS, LR, record_property)
    # #21's bar is per class: background alone reads ~99, so a mIoU bar passes weak objects
    assert metrics['IoU.road_beacon'] >= 85 and metrics['IoU.barrier'] >= 85, metrics
