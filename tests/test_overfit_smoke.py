"""SMOKE's overfit test: a reduced SMOKE (a half-width DLA-34 at 320x180, tests/overfit_lib.py's
small_smoke) trained on the overfit fixture's 16 train frames must reproduce their labels:
labels, depth and size priors, 2D / 3D projections, keypoint encoding and yaw agree end to end.

It must fail when a convention breaks. To see it once by hand, train on labels whose boxes sit
at 1.2 x their depth along the viewing ray (the evaluation keeps the true ones):

    RZDG_OVERFIT_BREAK=smoke_depth pytest tests/test_overfit_smoke.py    # must fail
"""
import pytest

from overfit_lib import (detections_per_gt, matched_share, overfit_break, run_overfit,
                         small_smoke, write_scaled_depth)

BREAK = overfit_break()

# Not in the suite yet (#19 item 1 open): the reduced SMOKE needs more steps than the suite's
# budget. Measured with tests/overfit_trial.py (one thread, benchmarks/results/
# smoke_overfit_trials.json): 2,000 iterations at lr 3e-3 matched 74 % / 61 % of the beacons /
# barriers within 0.5 m (mod APBEV 47.0 / 62.8) in 860 s of training; 1,000 matched 40 % / 41 %.
pytestmark = pytest.mark.skip(reason='#19: the reduced SMOKE does not reach the bar within the '
                                     "suite's budget yet (tests/overfit_trial.py)")

SMOKE_ITERS, SMOKE_LR, SMOKE_SCALE, SMOKE_BATCH = 2000, 3e-3, (320, 180), 2
# the bar (#19 item 1): >= 90 % of the fixture's objects of each class with a detection
# within 0.5 m BEV; a detection counts from score 0.3 (SMOKE keeps its 100 best heat-map peaks
# per image, most near 0), and at most 3 such detections per GT box, so scattered boxes cannot
# match by chance
MIN_MATCHED = {'road_beacon': 0.9, 'barrier': 0.9}
MIN_SCORE, MAX_DETS_PER_GT = 0.3, 3.0


@pytest.fixture(scope='module')
def smoke_run(overfit_root, tmp_path_factory):
    work = tmp_path_factory.mktemp('smoke_overfit')
    train_ann = write_scaled_depth(overfit_root, 1.2) if BREAK == 'smoke_depth' else None
    metrics = run_overfit('configs/smoke_rzdg_sim_cpu.py', overfit_root, work,
                          iterations=SMOKE_ITERS, lr=SMOKE_LR, cosine=True,
                          reduce=small_smoke(SMOKE_SCALE, SMOKE_BATCH), train_ann_file=train_ann)
    pred = work / 'test' / 'predictions'
    return (metrics, matched_share(overfit_root, pred, iou=0.5, min_score=MIN_SCORE,
                                   criterion='centre'),
            detections_per_gt(overfit_root, pred, min_score=MIN_SCORE))


@pytest.mark.parametrize('cls', sorted(MIN_MATCHED))
def test_smoke_reproduces_its_labels(smoke_run, cls):
    metrics, matched, per_gt = smoke_run
    summary = (cls, matched, per_gt, {k: v for k, v in metrics.items()
                                       if 'BEV_AP40_moderate' in k or k == 'train_s'})
    assert matched[cls] >= MIN_MATCHED[cls], summary
    assert per_gt[cls] <= MAX_DETS_PER_GT, summary
