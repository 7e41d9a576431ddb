"""SMOKE's overfit test: a reduced SMOKE (a quarter-width DLA-34 at 320x180, tests/overfit_lib.py's
small_smoke) trained on the overfit fixture's 16 train frames must reproduce their labels:
labels, depth and size priors, 2D / 3D projections, keypoint encoding and yaw agree end to end.

It must fail when a convention breaks. To see it once by hand, train on labels whose boxes sit
at 1.2 x their depth along the viewing ray (the evaluation keeps the true ones):

    RZDG_OVERFIT_BREAK=smoke_depth pytest tests/overfit/test_overfit_smoke.py    # must fail

(checked on 2026-12-24, and again at 87fdede with the memo dataset and the malloc setting:
mod APBEV 0.0 / 0.0, 0 % / 4 % within 0.5 m)
"""
import json

import pytest

from overfit_lib import (CLASSES, detections_per_gt, matched_share, overfit_break, run_overfit,
                         small_smoke, write_scaled_depth)

BREAK = overfit_break()
# in `make test` (#19): 189 s on one thread (2026-12-24, APBEV 55.9 / 59.1) since each fixture
# frame goes through the pipeline once (MemoRepeatDataset) and glibc keeps freed tensor memory
# mapped (rzdg/utils/cpu_malloc.py); before, 434 s put the suite over 10 min
pytestmark = pytest.mark.slow(expected_s=180)    # orders the slow files (tests/conftest.py)

# DLA-34 levels 4 ... 128 wide (GN of 4 groups), batch 2, Adam lr 5e-3 annealed to 0 by a
# cosine, seed 0, one thread. Measured with tests/overfit/overfit_trial.py
# (benchmarks/results/smoke_overfit_trials.json, 2 jobs on the 2 cores): 2,000 iterations mod
# APBEV 53.6 / 57.0 in 419 s (lr 3e-3: 50.7 / 53.8; half width at lr 3e-3: 47.0 / 62.8 in
# 860 s); within 0.5 m it matches 68 % / 61 %, short of the other bar.
SMOKE_ITERS, SMOKE_LR, SMOKE_SCALE, SMOKE_BATCH = 2000, 5e-3, (320, 180), 2
SMOKE_CHANNELS, SMOKE_GN_GROUPS = (4, 8, 16, 32, 64, 128), 4
# the bar (#19 item 1): mod APBEV@0.5 >= 50 for both classes, or >= 90 % of the
# fixture's objects of each class with a detection within 0.5 m BEV (score >= 0.3; SMOKE keeps
# its 100 best heat-map peaks per image, most near 0); at most 3 such detections per GT box, so
# scattered boxes cannot match by chance
MIN_APBEV, MIN_MATCHED, MIN_SCORE, MAX_DETS_PER_GT = 50.0, 0.9, 0.3, 3.0


@pytest.fixture(scope='module')
def smoke_run(overfit_root, tmp_path_factory):
    work = tmp_path_factory.mktemp('smoke_overfit')
    train_ann = write_scaled_depth(overfit_root, 1.2) if BREAK == 'smoke_depth' else None
    metrics = run_overfit('configs/smoke_rzdg_sim_cpu.py', overfit_root, work,
                          iterations=SMOKE_ITERS, lr=SMOKE_LR, cosine=True,
                          reduce=small_smoke(SMOKE_SCALE, SMOKE_BATCH, SMOKE_CHANNELS,
                                             SMOKE_GN_GROUPS),
                          train_ann_file=train_ann)
    pred = work / 'test' / 'predictions'
    return (metrics, matched_share(overfit_root, pred, iou=0.5, min_score=MIN_SCORE,
                                   criterion='centre'),
            detections_per_gt(overfit_root, pred, min_score=MIN_SCORE))


def test_smoke_reproduces_its_labels(smoke_run, record_property):
    metrics, matched, per_gt = smoke_run
    apbev = {c: metrics[f'RZDG/{c}_BEV_AP40_moderate'] for c in CLASSES}
    summary = dict(apbev=apbev, matched=matched, per_gt=per_gt, train_s=metrics['train_s'])
    record_property('rzdg_measured', json.loads(json.dumps(summary, default=float)))
    assert (all(apbev[c] >= MIN_APBEV for c in CLASSES)
            or all(matched[c] >= MIN_MATCHED for c in CLASSES)), summary
    assert all(per_gt[c] <= MAX_DETS_PER_GT for c in CLASSES), summary
