"""Detection-error analysis of a detector's per-frame KITTI result files against a split's GT.

    python tools/analyze_detections.py --data ROOT --pred DIR [--split val] --json OUT \
        [--png OUT] [--match-m 0.5] [--iou 0.5] [--score-thresholds 0.1,0.2,0.3,0.5]

``DIR`` is what ``tools/test.py`` writes (``<work_dir>/predictions``: one ``<frame>.txt`` per
frame of the split, 16 columns). Recall by range / occlusion / LiDAR points per class and
barrier kind, TP errors, FP causes, score histograms and persistence; the JSON schema is in
docs/detection_errors.md. Pure numpy: neither torch nor mmdet3d is loaded.
"""
from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from rzdg.datasets.readers import IGNORE_CLASS, RZDGFormatError, RZDGRoot  # noqa: E402
from rzdg.datasets.scenes import frame_objects, split_frames  # noqa: E402
from rzdg.evaluation.detection_errors import (SCORE_THRESHOLDS, FrameBoxes,  # noqa: E402
                                              detection_error_report)
from rzdg.evaluation.detection_matching import Matcher  # noqa: E402
from rzdg.structures.frames import cam_boxes_to_lidar, points_in_lidar_boxes  # noqa: E402


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--data', required=True, type=Path, help='RZDG dataset root')
    p.add_argument('--pred', required=True, type=Path, help='per-frame KITTI result files')
    p.add_argument('--split', default='val')
    p.add_argument('--json', required=True, type=Path, help='report to write')
    p.add_argument('--png', type=Path, help='also write a figure (centre matching)')
    p.add_argument('--match-m', type=float, default=0.5,
                   help='TP: same class, BEV centre distance <= this (m); also the FP "near"')
    p.add_argument('--iou', type=float, default=0.5,
                   help='second matching at 3D IoU >= this (0: skip it)')
    p.add_argument('--score-thresholds', default=','.join(f'{t:g}' for t in SCORE_THRESHOLDS))
    p.add_argument('--no-progress', action='store_true')
    return p.parse_args(argv)


def check_prediction_files(pred_dir: Path, frame_ids, split: str) -> None:
    """Every frame of the split needs its result file (tools/test.py writes empty ones)."""
    if not pred_dir.is_dir():
        raise RZDGFormatError(pred_dir, 'prediction directory does not exist')
    missing = [f for f in frame_ids if not (pred_dir / f'{f}.txt').is_file()]
    if missing:
        raise RZDGFormatError(pred_dir / f'{missing[0]}.txt',
                              f'missing prediction file ({len(missing)} of the {len(frame_ids)} '
                              f'{split} frames have none)')


def _lidar_boxes(objects, calib) -> np.ndarray:
    return cam_boxes_to_lidar(np.array([o.box_cam for o in objects]).reshape(-1, 7), calib)


def read_frame(root: RZDGRoot, frame_id: str, pred_dir: Path) -> FrameBoxes:
    """GT (labels without DontCare, track ids, points in each box) and detections of a frame."""
    calib = root.calib(frame_id)
    labels = root.labels(frame_id)
    track = root.track_ids(frame_id, len(labels))
    keep = [i for i, o in enumerate(labels) if o.cls != IGNORE_CLASS]
    gt = [labels[i] for i in keep]
    gt_boxes = _lidar_boxes(gt, calib)
    points = root.lidar(frame_id)
    dets = [o for o in frame_objects(root, frame_id, pred_dir) if o.cls != IGNORE_CLASS]
    return FrameBoxes(
        frame_id=frame_id, gt_boxes=gt_boxes, gt_classes=[o.cls for o in gt],
        gt_occluded=[o.occluded for o in gt],
        gt_lidar_points=points_in_lidar_boxes(points, gt_boxes).sum(axis=0),
        gt_object_ids=track[keep] if track is not None else np.full(len(gt), -1),
        det_boxes=_lidar_boxes(dets, calib), det_classes=[o.cls for o in dets],
        det_scores=[o.score for o in dets], scene=root.scene_of(frame_id))


def place_in_scenes(root: RZDGRoot, frames) -> None:
    """Timestamps and LiDAR -> scene-ENU transforms of the frames that are in a scene."""
    from rzdg.geo.exact import SceneFrame
    by_scene = defaultdict(list)
    for frame in frames:
        if frame.scene is not None:
            by_scene[frame.scene].append(frame)
    for scene, members in by_scene.items():
        seq = root.scenes()[scene]
        stamp = dict(zip(seq.frame_ids, seq.timestamps_s))
        world = SceneFrame([root.pose(f.frame_id) for f in members],
                           [root.calib(f.frame_id) for f in members])
        for frame, lidar_to_world in zip(members, world.lidar_to_enu):
            frame.timestamp_s = float(stamp[frame.frame_id])
            frame.lidar_to_world = lidar_to_world


def load_frames(root: RZDGRoot, split: str, pred_dir: Path, progress: bool = True):
    from tqdm import tqdm
    frame_ids = split_frames(root, split)
    check_prediction_files(pred_dir, frame_ids, split)
    frames = [read_frame(root, f, pred_dir)
              for f in tqdm(frame_ids, desc='analyze_detections', unit='frame',
                            disable=not progress)]
    place_in_scenes(root, frames)
    return frames


def main(argv=None) -> int:
    args = parse_args(argv)
    from rzdg.utils.io import atomic_dump_json
    from rzdg.utils.provenance import data_seed, git_commit, machine_description
    thresholds = [float(t) for t in args.score_thresholds.split(',') if t.strip()]
    matchers = [Matcher('centre', args.match_m, near_m=args.match_m)]
    if args.iou > 0:
        matchers.append(Matcher('iou3d', args.iou, near_m=args.match_m))
    try:
        frames = load_frames(RZDGRoot(args.data), args.split, args.pred, not args.no_progress)
    except RZDGFormatError as err:
        print(f'error: {err}', file=sys.stderr)
        return 1
    report = dict(
        data_root=str(args.data), pred_dir=str(args.pred), split=args.split,
        seed=data_seed(args.data), commit=git_commit(REPO), machine=machine_description(),
        command=' '.join(['python', 'tools/analyze_detections.py', *(argv or sys.argv[1:])]),
        **detection_error_report(frames, matchers, thresholds))
    atomic_dump_json(args.json, report)
    centre = report['matchings'][matchers[0].name]
    for cls, rows in centre['summary'].items():
        print(cls, ' '.join(f'R@{t}={r["recall"]}' for t, r in rows.items()))
    if args.png:
        from rzdg.evaluation.detection_error_plot import plot_detection_errors
        plot_detection_errors(args.png, centre, thresholds,
                              f'{args.pred} on {args.data} ({args.split}), {matchers[0].name}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
