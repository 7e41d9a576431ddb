"""Pictures of a learning-benchmark run: the learning curve, and predictions against ground
truth on a few val frames (BEV for LiDAR models, image overlay for camera and segmentation)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rzdg.format import RZDGRoot, read_label
from rzdg.structures.frames import cam_boxes_to_lidar, lidar_box_corners
from rzdg.utils.io import atomic_path

COLOURS = {'road_beacon': 'tab:orange', 'barrier': 'tab:red'}
SEG_COLOURS = np.array([[0, 0, 0], [255, 128, 0], [220, 0, 40]], np.uint8)


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=90, format='png', bbox_inches='tight')
    _plt().close(fig)


def plot_curve(curve: dict, path: Path, title: str):
    """Training loss (left axis) and the validation metrics (right axis) against iterations."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    its = [r['iter'] for r in curve['train']]
    ax.plot(its, [r['loss'] for r in curve['train']], color='tab:blue', lw=1, label='train loss')
    ax.set_xlabel('iteration')
    ax.set_ylabel('loss')
    ax.set_yscale('log')
    right = ax.twinx()
    keys = [k for k in ('RZDG/road_beacon_3D_AP40_moderate', 'RZDG/barrier_3D_AP40_moderate',
                        'mIoU', 'IoU.road_beacon', 'IoU.barrier') if any(k in v for v in
                                                                         curve['val'])]
    for key, colour in zip(keys, ('tab:orange', 'tab:red', 'tab:green', 'tab:purple', 'k')):
        rows = [v for v in curve['val'] if key in v]
        right.plot([v['iter'] for v in rows], [v[key] for v in rows], 'o-', color=colour,
                   label=key.replace('RZDG/', '').replace('_AP40_moderate', ' mod AP40'))
    right.set_ylabel('val metric (%)')
    right.set_ylim(0, 100)
    lines = ax.get_legend_handles_labels()[0] + right.get_legend_handles_labels()[0]
    ax.legend(lines, [h.get_label() for h in lines], loc='upper center', fontsize=8, ncol=2)
    ax.set_title(title)
    _save(fig, path)


def _val_frames(root: RZDGRoot, count: int, max_depth_m: float = 30.0) -> list[str]:
    """The ``count`` val frames with the most labelled objects closer than ``max_depth_m``,
    in frame order."""
    frames = root.split('val')
    near = [sum(o.location_rect[2] < max_depth_m for o in root.labels(f)) for f in frames]
    best = sorted(range(len(frames)), key=lambda i: (-near[i], i))[:count]
    return [frames[i] for i in sorted(best)]


def _bev_boxes(ax, labels, calib, style):
    if not labels:
        return
    boxes = cam_boxes_to_lidar(np.stack([o.box_cam for o in labels]), calib)
    for obj, corners in zip(labels, lidar_box_corners(boxes)):
        xy = corners[[0, 1, 2, 3, 0], :2]
        ax.plot(xy[:, 1], xy[:, 0], style, color=COLOURS.get(obj.cls, 'k'), lw=1.2)


def plot_bev(root: Path, pred_dir: Path, path: Path, title: str, count: int = 4,
             x_max_m: float = 46.0, y_half_m: float = 15.0):
    """LiDAR points, GT boxes (solid) and predicted boxes (dashed) from above, per val frame."""
    plt = _plt()
    data = RZDGRoot(root)
    frames = _val_frames(data, count)
    fig, axes = plt.subplots(1, len(frames), figsize=(4 * len(frames), 6), squeeze=False)
    for ax, frame_id in zip(axes[0], frames):
        points = data.lidar(frame_id)
        keep = (points[:, 0] > 0) & (points[:, 0] < x_max_m) & (np.abs(points[:, 1]) < y_half_m)
        ax.scatter(points[keep, 1], points[keep, 0], s=0.2, c='0.6')
        calib = data.calib(frame_id)
        _bev_boxes(ax, data.labels(frame_id), calib, '-')
        pred_file = Path(pred_dir) / f'{frame_id}.txt'
        preds = read_label(pred_file, with_score=True) if pred_file.is_file() else []
        _bev_boxes(ax, [p for p in preds if (p.score or 0) >= 0.3], calib, '--')
        ax.set_xlim(y_half_m, -y_half_m)    # left of the car on the left
        ax.set_ylim(0, x_max_m)
        ax.set_aspect('equal')
        ax.set_title(f'{frame_id}: GT solid, pred (score >= 0.3) dashed', fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def plot_image_boxes(root: Path, pred_dir: Path, path: Path, title: str, count: int = 3):
    """The camera image with GT (solid) and predicted (dashed) 3D boxes projected."""
    plt = _plt()
    data = RZDGRoot(root)
    frames = _val_frames(data, count)
    fig, axes = plt.subplots(len(frames), 1, figsize=(10, 5.6 * len(frames)), squeeze=False)
    for ax, frame_id in zip(axes[:, 0], frames):
        ax.imshow(data.image(frame_id))   # RGB
        calib = data.calib(frame_id)
        pred_file = Path(pred_dir) / f'{frame_id}.txt'
        preds = read_label(pred_file, with_score=True) if pred_file.is_file() else []
        for labels, style in ((data.labels(frame_id), '-'),
                              ([p for p in preds if (p.score or 0) >= 0.3], '--')):
            if not labels:
                continue
            boxes = cam_boxes_to_lidar(np.stack([o.box_cam for o in labels]), calib)
            for obj, corners in zip(labels, lidar_box_corners(boxes)):
                rect = calib.lidar_to_rect(corners)
                if (rect[:, 2] < 0.5).any():       # a corner behind the camera
                    continue
                uv = calib.project_rect(rect)
                for a, b in ((0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
                             (0, 4), (1, 5), (2, 6), (3, 7)):
                    ax.plot(uv[[a, b], 0], uv[[a, b], 1], style,
                            color=COLOURS.get(obj.cls, 'k'), lw=0.8)
        ax.set_axis_off()
        ax.set_title(f'{frame_id}: GT solid, pred (score >= 0.3) dashed', fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def seg_picture_frames(data: RZDGRoot, frames: list, count: int) -> list:
    """The ``count`` frames of ``frames`` with the most object pixels, at most one per scene
    (the first val frames are often a scene's empty start, their objects a few pixels)."""
    pixels = {f: int(np.count_nonzero((m := data.mask(f)) != 0) - np.count_nonzero(m == 255))
              for f in frames}
    chosen, scenes = [], set()
    for frame_id in sorted(frames, key=lambda f: -pixels[f]):
        scene = data.scene_of(frame_id) or frame_id
        if scene not in scenes and pixels[frame_id] > 0:
            chosen.append(frame_id)
            scenes.add(scene)
        if len(chosen) == count:
            break
    return sorted(chosen)


def _blend(image: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The class colours over the image where ``mask`` is an object, half transparent."""
    out = image.astype(np.float32)
    objects = (mask != 0) & (mask != 255)
    out[objects] = 0.4 * out[objects] + 0.6 * SEG_COLOURS[mask[objects]]
    return out.astype(np.uint8)


def plot_segmentation(root: Path, config: Path, ckpt: Path, path: Path, title: str,
                      count: int = 3):
    """Image, ground-truth mask and predicted mask (blended over the image) of the val frames
    with the most object pixels (mmseg inference)."""
    from mmseg.apis import inference_model, init_model
    plt = _plt()
    data = RZDGRoot(root)
    frames = seg_picture_frames(
        data, (Path(root) / 'ImageSets' / 'seg_val.txt').read_text().split(), count)
    model = init_model(str(config), str(ckpt), device='cpu')
    fig, axes = plt.subplots(len(frames), 3, figsize=(15, 2.9 * len(frames)), squeeze=False)
    for row, frame_id in zip(axes, frames):
        image = data.image(frame_id)
        pred = inference_model(model, str(data.path(frame_id, 'image_0')))
        pred_mask = pred.pred_sem_seg.data[0].cpu().numpy()
        row[0].imshow(image)   # RGB
        row[1].imshow(_blend(image, data.mask(frame_id)))
        row[2].imshow(_blend(image, pred_mask))
        for ax, name in zip(row, ('image', 'ground truth', 'prediction')):
            ax.set_axis_off()
            ax.set_title(f'{frame_id} {name}', fontsize=8)
    fig.suptitle(f'{title} (beacon orange, barrier red)')
    _save(fig, path)
