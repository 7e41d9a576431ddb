"""Overfit tests: a reduced model trained on a tiny fixture must reproduce that fixture's own
labels (tests/overfit_lib.py). The cheapest proof that labels, anchors, box coding, yaw, box
bottoms, class order and image / mask alignment agree end to end through mmengine's loop.

The PointPillars test must fail when a convention breaks. To see it once by hand, train on
labels with l and w swapped (the evaluation keeps the true ones):

    RZDG_OVERFIT_BREAK=swap_lw pytest tests/overfit/test_overfit.py    # must fail on barriers
"""
import pytest

from overfit_lib import (matched_share, overfit_break, run_overfit, small_pointpillars,
                         write_swapped_length_width)

# minutes of training: `pytest -m "not slow"` skips it; expected_s orders the slow files
# (tests/conftest.py)
pytestmark = pytest.mark.slow(expected_s=90)

BREAK = overfit_break()

# A 16/32/64 PointPillars at batch 1 on the fixture's 16 train frames, AdamW lr 3e-3 annealed
# by a cosine to 0, BN momentum 0.1 in every BN (the pillar net's included), seed 0. Measured
# on one thread: 400 iterations matched 65 % / 89 % of the beacons / barriers on the 128-beam
# fixture; 700 on the 64-beam one 98 % / 96 % (mod AP3D 98.7 / 84.4) in 142 s of training, 600
# only 82 % / 85 %; a higher peak rate with a warm-up (6e-3, 1e-2) did worse than more
# iterations. CPU numerics differ between machines: on another 2-core machine (2026-12-22) the
# same 700 iterations matched 89.5 % / 93.5 % (below the bar, also at the commit before any of
# that day's changes) and 900 matched 98.2 % / 95.7 % in ~190 s, so 900.
PP_ITERS, PP_LR = 900, 3e-3
# the bar (#17 item 5): >= 90 % of the fixture's GT boxes of each class matched at
# 3D IoU >= 0.5 by a detection above the detector's output floor (score 0.1)
MIN_MATCHED = {'road_beacon': 0.9, 'barrier': 0.9}


@pytest.fixture(scope='module')
def pointpillars_run(overfit_root, tmp_path_factory):
    work = tmp_path_factory.mktemp('pp_overfit')
    train_ann = write_swapped_length_width(overfit_root) if BREAK == 'swap_lw' else None
    metrics = run_overfit('configs/pointpillars_rzdg_sim_cpu.py', overfit_root, work,
                          iterations=PP_ITERS, reduce=small_pointpillars, lr=PP_LR, cosine=True,
                          train_ann_file=train_ann)
    return metrics, matched_share(overfit_root, work / 'test' / 'predictions')


@pytest.mark.parametrize('cls', sorted(MIN_MATCHED))
def test_pointpillars_reproduces_its_labels(pointpillars_run, cls, record_property):
    metrics, matched = pointpillars_run
    record_property('rzdg_measured', {  # plain floats: xdist hands them to the controller
        'matched_iou3d_0_5': round(float(matched[cls]), 4),
        'AP3D_AP40_moderate': round(float(metrics[f'RZDG/{cls}_3D_AP40_moderate']), 2),
        'train_s': round(float(metrics['train_s']), 1)})
    assert matched[cls] >= MIN_MATCHED[cls], (cls, matched, {
        k: v for k, v in metrics.items() if '3D_AP40_moderate' in k or k == 'train_s'})
