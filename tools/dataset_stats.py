"""Dataset statistics used to design configs (anchor sizes, ranges, voxel budgets).

    python tools/dataset_stats.py --root data/rzdg_sim [--split train] [--json out.json]

Prints, per class: box count, size (l, w, h) mean/std — the anchor sizes —, bottom-height mean,
camera depth mean/std (SMOKE's depth prior), range of box centres in LiDAR x/y/z, and LiDAR
points per box.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rzdg.datasets.readers import CLASSES, RZDGFormatError, RZDGRoot  # noqa: E402
from rzdg.structures.frames import cam_boxes_to_lidar, points_in_lidar_boxes  # noqa: E402
from rzdg.utils.io import atomic_dump_json  # noqa: E402


def collect_boxes(root: RZDGRoot, frame_ids) -> dict[str, dict[str, np.ndarray]]:
    """LiDAR boxes (N, 7) and points-in-box counts (N,) per class over the frames."""
    boxes = {c: [] for c in CLASSES}
    counts = {c: [] for c in CLASSES}
    depths = {c: [] for c in CLASSES}
    for frame_id in tqdm(frame_ids, desc='frames'):
        labels = [o for o in root.labels(frame_id) if o.cls in CLASSES]
        if not labels:
            continue
        lidar_boxes = cam_boxes_to_lidar(np.stack([o.box_cam for o in labels]),
                                         root.calib(frame_id))
        inside = points_in_lidar_boxes(root.lidar(frame_id), lidar_boxes).sum(0)
        for obj, box, n in zip(labels, lidar_boxes, inside):
            boxes[obj.cls].append(box)
            counts[obj.cls].append(n)
            depths[obj.cls].append(obj.location_rect[2])
    return {c: {'boxes': np.reshape(boxes[c], (-1, 7)), 'points': np.array(counts[c]),
                'depths': np.array(depths[c])} for c in CLASSES}


def summarize(per_class) -> dict:
    stats = {}
    for cls, data in per_class.items():
        b, n = data['boxes'], data['points']
        if not len(b):
            stats[cls] = {'count': 0}
            continue
        stats[cls] = {
            'count': int(len(b)),
            'size_lwh_mean_m': b[:, 3:6].mean(0).round(3).tolist(),
            'size_lwh_std_m': b[:, 3:6].std(0).round(3).tolist(),
            'bottom_z_mean_m': round(float(b[:, 2].mean()), 3),
            'camera_depth_mean_std_m': [round(float(data['depths'].mean()), 2),
                                        round(float(data['depths'].std()), 2)],
            'centre_min_xyz_m': b[:, :3].min(0).round(2).tolist(),
            'centre_max_xyz_m': b[:, :3].max(0).round(2).tolist(),
            'points_per_box_mean': round(float(n.mean()), 1),
            'points_per_box_median': float(np.median(n)),
            'boxes_without_points': int((n == 0).sum()),
        }
    return stats


def main(argv=None):
    parser = argparse.ArgumentParser(description='RZDG dataset statistics')
    parser.add_argument('--root', required=True)
    parser.add_argument('--split', default='train')
    parser.add_argument('--json', help='also write the statistics to this JSON file')
    args = parser.parse_args(argv)
    try:
        root = RZDGRoot(args.root)
        stats = summarize(collect_boxes(root, root.split(args.split)))
    except RZDGFormatError as err:
        print(f'error: {err}', file=sys.stderr)
        return 1
    for cls, s in stats.items():
        print(f'{cls}:')
        for key, value in s.items():
            print(f'  {key:24s} {value}')
    if args.json:
        atomic_dump_json(args.json, stats)
    return 0


if __name__ == '__main__':
    sys.exit(main())
