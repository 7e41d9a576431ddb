"""The tracker's outputs on recorded runs stay bit-identical: deterministic drives of noisy,
flickering and duplicated detections of both classes (with false positives), tracked with the
default and the paper's settings, against tests/data/tracker_reference.json, which the
tracker of commit b3a6d23 wrote and the default's 1.75 m barrier gate (2e64ea2) rewrote; with
the 2 m gate before, the runs still equal the old file (``python
tests/tracking/test_tracker_reference.py --write`` rewrites it: only for an intended change of
behaviour, said in the commit)."""
import json
import sys
from pathlib import Path

import numpy as np

from rzdg.geo.config import DEFAULT_CONFIG, PAPER_CONFIG
from rzdg.tracking.config import load_tracker_config
from rzdg.tracking.tracker import RZDGTracker

REFERENCE = Path(__file__).resolve().parents[1] / 'data' / 'tracker_reference.json'
CLASSES = ('road_beacon', 'barrier')


def _drive(seed: int, steps: int = 40):
    """Per step: boxes, classes, scores, det ids, ranges, timestamp and the ego motion of a
    sensor-frame drive (objects move by minus the ego's 1 m per step and a slight turn)."""
    rng = np.random.default_rng(seed)
    n = 12
    objects = np.column_stack([rng.uniform(5, 60, n), rng.uniform(-8, 8, n),
                               np.full(n, -1.9), np.where(np.arange(n) % 3, 0.3, 2.1),
                               np.where(np.arange(n) % 3, 0.35, 0.4), np.full(n, 1.0),
                               rng.uniform(-np.pi, np.pi, n)])
    cls = np.array([CLASSES[int(k % 3 == 0)] for k in range(n)], dtype=object)
    yaw_rate = 0.01
    motion = np.eye(4)
    motion[:2, :2] = [[np.cos(yaw_rate), np.sin(yaw_rate)], [-np.sin(yaw_rate), np.cos(yaw_rate)]]
    motion[:3, 3] = motion[:3, :3] @ np.array([-1.0, 0.0, 0.0])
    frames, next_id = [], 0
    for step in range(steps):
        seen = rng.random(n) < 0.8
        boxes = objects[seen].copy()
        boxes[:, :2] += rng.normal(0, 0.1 + 0.005 * np.abs(boxes[:, :1]), (len(boxes), 2))
        scores = rng.uniform(0.25, 0.95, len(boxes))
        dup = rng.random(len(boxes)) < 0.15           # duplicates beside the box
        extra = boxes[dup].copy()
        extra[:, 0] += 0.2
        fps = np.column_stack([rng.uniform(5, 50, 2), rng.uniform(-10, 10, 2), np.full(2, -1.9),
                               np.full(2, 0.3), np.full(2, 0.35), np.ones(2),
                               rng.uniform(-3, 3, 2)])
        all_boxes = np.concatenate([boxes, extra, fps])
        all_cls = np.concatenate([cls[seen], cls[seen][dup], np.array(CLASSES, dtype=object)])
        all_scores = np.concatenate([scores, scores[dup] * 0.8, rng.uniform(0.2, 0.5, 2)])
        ids = np.arange(next_id, next_id + len(all_boxes))
        next_id += len(all_boxes)
        frames.append(dict(boxes=all_boxes, classes=all_cls, scores=all_scores, det_ids=ids,
                           ranges=np.hypot(all_boxes[:, 0], all_boxes[:, 1]),
                           timestamp=0.4 * step, ego_motion=motion if step else None))
        objects = np.concatenate([(motion[:3, :3] @ objects[:, :3].T).T + motion[:3, 3],
                                  objects[:, 3:6], objects[:, 6:] - yaw_rate], axis=1)
    return frames


def reference_runs() -> dict:
    """Per (config, seed): every step's returned ids and the finished tracklets."""
    out = {}
    for name, path in (('default', DEFAULT_CONFIG), ('paper', PAPER_CONFIG)):
        cfg = load_tracker_config(path)
        for seed in (0, 1):
            tracker = RZDGTracker.from_config(cfg)
            tracker.reset()
            frames = _drive(seed)
            ids = [tracker.step(**f).tolist() for f in frames]
            tracklets = [dict(track_id=t.track_id, cls=t.cls, steps=t.steps.tolist(),
                              det_ids=np.asarray(t.det_ids).tolist(), scores=t.scores.tolist())
                         for t in tracker.finish()]
            out[f'{name}/{seed}'] = dict(step_ids=ids, tracklets=tracklets)
    return out


def test_tracker_outputs_equal_the_recorded_runs():
    recorded = json.loads(REFERENCE.read_text())
    fresh = json.loads(json.dumps(reference_runs()))
    assert set(fresh) == set(recorded)
    for key in recorded:
        assert fresh[key]['step_ids'] == recorded[key]['step_ids'], key
        assert fresh[key]['tracklets'] == recorded[key]['tracklets'], key
    # the runs exercise what they should: births, confirmations, deaths, both classes
    default = recorded['default/0']['tracklets']
    assert {t['cls'] for t in default} == set(CLASSES) and len(default) > 12


if __name__ == '__main__' and sys.argv[1:] == ['--write']:
    REFERENCE.write_text(json.dumps(reference_runs(), separators=(',', ':')) + '\n')
    print(f'wrote {REFERENCE}')
