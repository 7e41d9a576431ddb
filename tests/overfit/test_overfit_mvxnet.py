"""MVXNet's overfit test (#20 item 1): a reduced MVXNet (tests/overfit_lib.py's small_mvxnet: a
32-wide ResNet-18 / FPN image branch at 320x180, PointFusion, the recipe's 0.05 m dynamic voxels
through a 3-stage sparse encoder, a 3-level SECOND and the recipe's head and anchors) trained on
the overfit fixture's 16 train frames must reproduce their labels: image and point inputs, the
fusion's projection, labels, anchors, box coding and yaw agree end to end.

It must fail when a convention breaks. To see it once by hand, train on labels with l and w
swapped (the evaluation keeps the true ones):

    RZDG_OVERFIT_BREAK=swap_lw pytest tests/overfit/test_overfit_mvxnet.py    # must fail

(checked on 2026-12-24 with this reduction and schedule: 0 % / 0 % of the beacons / barriers
matched, mod AP3D 0.0 / 0.0. The beacons, nearly square, fail too: the contradicting barrier
targets slow the whole run; after 1,600 iterations of an earlier reduction the same break left
the beacons at 98 % and the barriers at 0 %.)
"""
import json

import pytest

from overfit_lib import (CLASSES, detections_per_gt, matched_share, overfit_break, run_overfit,
                         small_mvxnet, write_swapped_length_width)

BREAK = overfit_break()
# minutes of training: `pytest -m "not slow"` skips it; expected_s orders the slow files
# (tests/conftest.py)
pytestmark = pytest.mark.slow(expected_s=195)

# Measured with tests/overfit/overfit_trial.py (benchmarks/results/mvxnet_overfit_trials.json,
# two one-thread runs side by side, as in `make test`): 700 iterations matched 96.5 % / 93.5 %,
# mod AP3D 95.3 / 90.7, in 265 s; 500 only 68 % / 89 %. The 3-stage encoder keeps the sparse
# features at 0.2 m (a 4-stage one, at 0.4 m, matched 88 % of the beacons after 1,000
# iterations: they were ~0.1 m off); SECOND's levels at 0.4 / 0.8 / 1.6 m give the context that
# finds the barrier the LiDAR misses (0-6 points at 24-34 m in frames 0-7; at 0.2 / 0.4 / 0.8 m
# the run stayed at 87 %); a 16-wide image branch saved 5 % and fell below the bar.
MVX_ITERS, MVX_LR = 700, 3e-3
MVX_REDUCTION = dict(scale=(320, 180), sparse_width=4, img_width=32, pts_width=32,
                     sparse_stages=3, bev_strides=(2, 2, 2))
# the bar (#20 item 1): mod AP3D >= 90 for both classes, or >= 90 % of the fixture's GT
# boxes of each class matched at 3D IoU >= 0.5 by a detection above the output floor (0.1)
MIN_AP3D, MIN_MATCHED = 90.0, 0.9


@pytest.fixture(scope='module')
def mvxnet_run(overfit_root, tmp_path_factory):
    work = tmp_path_factory.mktemp('mvxnet_overfit')
    train_ann = write_swapped_length_width(overfit_root) if BREAK == 'swap_lw' else None
    metrics = run_overfit('configs/mvxnet_rzdg_sim_cpu.py', overfit_root, work,
                          iterations=MVX_ITERS, lr=MVX_LR, cosine=True,
                          reduce=small_mvxnet(**MVX_REDUCTION), train_ann_file=train_ann)
    pred = work / 'test' / 'predictions'
    return metrics, matched_share(overfit_root, pred), detections_per_gt(overfit_root, pred)


def test_mvxnet_reproduces_its_labels(mvxnet_run, record_property):
    metrics, matched, per_gt = mvxnet_run
    ap3d = {c: metrics[f'RZDG/{c}_3D_AP40_moderate'] for c in CLASSES}
    summary = dict(ap3d=ap3d, matched=matched, detections_per_gt=per_gt,
                   train_s=metrics['train_s'])
    record_property('rzdg_measured', json.loads(json.dumps(summary, default=float)))
    assert (all(ap3d[c] >= MIN_AP3D for c in CLASSES)
            or all(matched[c] >= MIN_MATCHED for c in CLASSES)), summary
